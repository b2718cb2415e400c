// One coverage world stepped from Python (see core_env.h).
#include "core_env.h"

#include <fmt/format.h>

#include <algorithm>

#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"

namespace sert::py {

using world::Env;
using world::Move;

ObsOptions ParseObsOptions(const std::string& frame, const std::string& kind, int window_radius,
                           int coarse_block, int coarse_radius, bool idle_input) {
  ObsOptions o;
  if (frame == "absolute") {
    o.spec = world::ObsFrame::kAbsolute;
  } else if (frame == "egocentric") {
    o.spec = world::ObsFrame::kEgocentric;
  } else if (frame == "window") {
    // learner.window_radius's, coarse_block's and coarse_radius's ranges (learner_config.h).
    if (window_radius < 1 || window_radius > 32 || coarse_block < 1 || coarse_block > 32 ||
        coarse_radius < 0 || coarse_radius > 32) {
      ThrowInput(
          "observation 'window': window_radius {}, coarse_block {}, coarse_radius {} (expected "
          "1..32, 1..32, 0..32, as learner.window_radius, coarse_block, coarse_radius)",
          window_radius, coarse_block, coarse_radius);
    }
    o.spec = world::ObsSpec(world::ObsFrame::kWindow, window_radius, coarse_block, coarse_radius,
                            idle_input);
  } else {
    ThrowInput("observation = '{}': expected one of absolute, egocentric, window", frame);
  }
  if (idle_input && o.spec.frame != world::ObsFrame::kWindow) {
    ThrowInput("idle_input = True is a scalar of the window observation (observation = '{}')",
               frame);
  }
  if (kind == "local") {
    o.kind = world::ObsKind::kLocal;
  } else if (kind == "local-only") {
    o.kind = world::ObsKind::kLocalOnly;
  } else {
    ThrowInput("obs_kind = '{}': expected local or local-only (MADQN's own-CDM view)", kind);
  }
  return o;
}

std::string FrameName(world::ObsFrame frame) {
  switch (frame) {
    case world::ObsFrame::kAbsolute:
      return "absolute";
    case world::ObsFrame::kEgocentric:
      return "egocentric";
    case world::ObsFrame::kWindow:
      return "window";
  }
  return "absolute";
}

int ObsSize(const world::World& world, const ObsOptions& obs) {
  return world::LocalObsSize(world.rows(), world.cols(), obs.spec);
}

void EncodeObservation(const Env& env, int uav, const ObsOptions& obs, world::LocalScratch& scratch,
                       float* out) {
  if (!env.alive(uav)) {
    std::fill(out, out + world::LocalObsSize(env.rows(), env.cols(), obs.spec), 0.0f);
    return;
  }
  world::EncodeLocal(world::MakeLocalView(env, uav, obs.kind, scratch, obs.spec), out);
}

uint8_t SafeMask(const Env& env, int uav, world::ObsKind kind) {
  if (!env.alive(uav)) return 0;
  world::LocalScratch scratch;
  // The frame does not change which moves are known to be blocked (observation.h).
  return world::SafeMoves(world::MakeLocalView(env, uav, kind, scratch), env.LegalMask(uav));
}

void CheckJointAction(const Env& env, const int32_t* actions, int env_index) {
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    const int32_t a = actions[i];
    const uint8_t legal = env.LegalMask(i);
    if (a >= 0 && a < world::kNumMoves && (legal >> a & 1) != 0) continue;
    const std::string label = env_index >= 0 ? fmt::format("env {}: ", env_index) : "";
    std::string moves;
    for (Move m : world::kAllMoves) {
      if ((legal >> static_cast<int>(m) & 1) == 0) continue;
      moves += fmt::format("{}{} ({})", moves.empty() ? "" : ", ", static_cast<int>(m),
                           world::MoveName(m));
    }
    if (a < 0 || a >= world::kNumMoves) {
      ThrowInput("{}step {}: action {} of uav_{}: expected a move 0..3 (legal: {})", label,
                 env.step(), a, i, moves);
    }
    const world::Pos p = env.pos(i);
    ThrowInput("{}step {}: UAV {} at [{}, {}] cannot move {} (masked; legal: {})", label,
               env.step(), i, p.row, p.col, world::MoveName(static_cast<Move>(a)), moves);
  }
}

// ---------------------------------------------------------------------------- Decision

bool Decision::alive(int uav) const {
  if (uav < 0 || uav >= env_.num_uavs()) {
    ThrowInput("UAV {} does not exist (the fleet has {})", uav, env_.num_uavs());
  }
  return env_.alive(uav);
}

void Decision::Observe(int uav, const ObsOptions& obs, float* out) {
  (void)alive(uav);
  EncodeObservation(env_, uav, obs, scratch_, out);
}

uint8_t Decision::LegalMask(int uav) const { return alive(uav) ? env_.LegalMask(uav) : 0; }

uint8_t Decision::PolicyMask(int uav, bool safe_moves, world::ObsKind kind) const {
  if (!alive(uav)) return 0;
  return safe_moves ? SafeMask(env_, uav, kind) : env_.LegalMask(uav);
}

void Decision::Choose(int uav, int action) {
  if (action < 0 || action >= world::kNumMoves) {
    ThrowInput("step {}: action {} of uav_{}: expected a move 0..3", env_.step(), action, uav);
  }
  env_.Choose(uav, static_cast<Move>(action));
}

// ---------------------------------------------------------------------------- CoreEnv

CoreEnv::CoreEnv(std::shared_ptr<const world::World> world, ObsOptions obs, uint64_t seed)
    : world_(std::move(world)),
      obs_(obs),
      obs_size_(ObsSize(*world_, obs)),
      env_(world_),
      run_seed_(seed) {}

void CoreEnv::Seed(uint64_t seed) {
  run_seed_ = seed;
  episode_ = 0;
}

void CoreEnv::Reset() {
  episode_seed_ = planners::EpisodeSeed(run_seed_, episode_++);
  env_.Reset(episode_seed_);
  started_ = true;
  for (auto& [name, planner] : planners_)
    planner->BeginEpisode(env_, planners::PolicySeed(episode_seed_));
}

int CoreEnv::state_size() const {
  return world::GlobalObsSize(env_.rows(), env_.cols(), env_.num_uavs());
}

void CoreEnv::CheckLive(const char* what) const {
  if (!started_) ThrowInput("{}() before reset(): call reset() first", what);
  if (env_.done()) {
    ThrowInput("{}() after the episode ended (step {}): call reset() first", what, env_.step());
  }
}

void CoreEnv::ObserveAll(float* out) {
  for (int i = 0; i < env_.num_uavs(); ++i)
    EncodeObservation(env_, i, obs_, scratch_, out + static_cast<ptrdiff_t>(i) * obs_size_);
}

void CoreEnv::Masks(uint8_t* out) const {
  for (int i = 0; i < env_.num_uavs(); ++i) {
    const uint8_t legal = env_.alive(i) && !env_.done() ? env_.LegalMask(i) : 0;
    for (int a = 0; a < world::kNumMoves; ++a) out[i * world::kNumMoves + a] = legal >> a & 1;
  }
}

void CoreEnv::State(float* out) const {
  world::Pos positions[world::kMaxUavs];
  world::EncodeGlobal(world::MakeGlobalView(env_, positions), out);
}

void CoreEnv::CellCodes(uint8_t* out) const {
  const world::GridMap& truth = env_.truth();
  for (int c = 0; c < truth.size(); ++c) {
    const world::Pos p = truth.At(c);
    out[c] = truth.BlockedAt(c) ? 2 : env_.Covered(p) ? 1 : 0;
  }
  const world::Pos ugv = env_.ugv_cell();
  if (truth.InBounds(ugv)) out[truth.Index(ugv)] = 3;
  for (int i = 0; i < env_.num_uavs(); ++i) {
    if (env_.alive(i)) out[truth.Index(env_.pos(i))] = static_cast<uint8_t>(10 + i);
  }
}

void CoreEnv::Step(const int32_t* actions, bool strict) {
  CheckLive("step");
  if (strict) {
    CheckJointAction(env_, actions);
  } else {
    for (int i = 0; i < env_.num_uavs(); ++i) {
      if (env_.alive(i) && (actions[i] < 0 || actions[i] >= world::kNumMoves)) {
        ThrowInput("step {}: action {} of uav_{}: expected a move 0..3", env_.step(), actions[i],
                   i);
      }
    }
  }
  for (int i = 0; i < env_.num_uavs(); ++i) {
    if (!env_.alive(i)) continue;
    if (strict) {
      env_.Choose(i, static_cast<Move>(actions[i]));
    } else {
      env_.ChooseUnmasked(i, static_cast<Move>(actions[i]));
    }
  }
  env_.Step();
  for (auto& [name, planner] : planners_) planner->EndStep(env_);
}

void CoreEnv::PlannerActions(const std::string& name, int32_t* out) {
  CheckLive("planner_actions");
  auto it = planners_.find(name);
  if (it == planners_.end()) {
    auto planner = planners::MakePlanner(name, *world_);
    planner->BeginEpisode(env_, planners::PolicySeed(episode_seed_));
    it = planners_.emplace(name, std::move(planner)).first;
  }
  Decision d(env_);
  for (int i = 0; i < env_.num_uavs(); ++i) {
    out[i] = -1;
    if (!env_.alive(i)) continue;
    const Move m = it->second->Act(d.env(), i);
    d.Choose(i, static_cast<int>(m));
    out[i] = static_cast<int32_t>(m);
  }
}

}  // namespace sert::py
