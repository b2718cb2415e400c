// Execution-time lookahead over a trained policy (see learned_lookahead.h).
#include "sert/fault/learned_lookahead.h"

#include "sert/core/error.h"
#include "sert/fault/lost_uav.h"
#include "sert/world/moves_and_collisions.h"

namespace sert::fault {

using world::Cell;
using world::Env;
using world::Pos;

namespace {
constexpr auto kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr auto kUncovered = static_cast<uint8_t>(Cell::kUncovered);
constexpr auto kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

LookaheadPolicy::LookaheadPolicy(FaultTolerantPolicy& inner, int horizon)
    : inner_(inner), horizon_(horizon) {
  if (horizon < 1 || horizon > kMaxHorizon) {
    ThrowInput("--lookahead {}: expected a number of simulated steps in [1, {}]", horizon,
               kMaxHorizon);
  }
  if (inner.obs_kind() != world::ObsKind::kLocal) {
    ThrowInput(
        "--lookahead needs a learner that observes the merged map (sert-dqn, qmix, vdn); this "
        "run's observes only its own map");
  }
}

LookaheadPolicy::LookaheadPolicy(std::unique_ptr<FaultTolerantPolicy> inner, int horizon)
    : LookaheadPolicy(*inner, horizon) {
  owned_ = std::move(inner);
}

void LookaheadPolicy::BeginEpisode(const Env& env, uint64_t seed) {
  inner_.BeginEpisode(env, seed);
  overrides_ = 0;
  decided_step_ = -1;
  choice_.fill(-1);
}

bool LookaheadPolicy::Blocked(Pos p) const {
  return model_.cdm[static_cast<size_t>(p.row * cols_ + p.col)] == kObstacle;
}

void LookaheadPolicy::SetModel(const Env& env) {
  rows_ = env.rows();
  cols_ = env.cols();
  step_ = env.step();
  max_steps_ = env.world().max_steps();
  mask_known_ = env.world().config().rules.mask_known_obstacles;
  const NetworkAssignment& a = inner_.assignment();
  learner_ = a.learner;
  SERT_CHECK(learner_ != nullptr);  // BeginEpisode first
  frame_ = learner_->obs_frame();
  const auto cells = static_cast<size_t>(rows_ * cols_);
  // What the UGV broadcast: its CDM with the cells its shadows predicted the lost UAVs cover.
  const uint8_t* cdm = env.ugv_broadcast_cdm();
  model_.cdm.assign(cdm, cdm + cells);
  const int n = env.num_uavs();
  model_.pos.assign(static_cast<size_t>(n), world::kNoPos);
  model_.idle.assign(static_cast<size_t>(n), 0);
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<size_t>(j);
    slot_[u] = a.slot[u];
    commanded_[u] = false;
    if (!env.alive(j) || env.retired(j) || slot_[u] < 0) continue;
    // The UGV plans for the UAVs it hears, from where they report to be; a lost UAV flies the
    // network in the model from where the UGV believes it is (its shadow's prediction, else
    // where it was last heard), and is not commanded.
    const bool heard = env.UgvHears(j);
    const Pos predicted = env.PredictedPos(j);
    const Pos p = heard ? env.pos(j) : predicted.Valid() ? predicted : env.UgvKnownPos(j);
    if (!p.Valid()) continue;
    commanded_[u] = heard;
    model_.pos[u] = p;
    // A UAV it hears reports its idle steps; of a lost one the UGV knows what its replica counts.
    model_.idle[u] = heard ? env.idle_steps(j) : inner_.KnownIdleSteps(j);
    model_.cdm[static_cast<size_t>(p.row * cols_ + p.col)] = kCovered;
  }
  blocked_.resize(cells);
  for (size_t k = 0; k < cells; ++k) blocked_[k] = model_.cdm[k] == kObstacle ? 1 : 0;
  completion_.SetModel(rows_, cols_, blocked_, max_steps_ - step_);
  none_.assign(static_cast<size_t>(n), world::kNoPos);
  no_force_.assign(static_cast<size_t>(n), -1);
  completion_state_.pos.resize(static_cast<size_t>(n));
}

void LookaheadPolicy::PolicyStep(const State& s, int step, const std::vector<Pos>& forced,
                                 std::vector<Pos>& targets) {
  const size_t n = s.pos.size();
  targets.assign(n, world::kNoPos);
  for (size_t j = 0; j < n; ++j) {
    const Pos here = s.pos[j];
    if (!here.Valid()) continue;
    if (forced[j].Valid()) {
      targets[j] = forced[j];
      continue;
    }
    // The view of a UAV in contact (world::MakeLocalView, world::SeeOthers): the model's map,
    // every other UAV of the model where it is, the targets chosen earlier in this step.
    world::LocalView v;
    v.frame = frame_;
    v.rows = rows_;
    v.cols = cols_;
    v.cdm = s.cdm.data();
    v.self = here;
    v.endurance_left = 1.0f - static_cast<float>(step) / static_cast<float>(max_steps_);
    v.connected = true;
    v.idle_steps = s.idle[j];
    for (size_t k = 0; k < n; ++k) {
      if (k != j && s.pos[k].Valid()) scratch_.others[v.num_others++] = s.pos[k];
    }
    for (size_t k = 0; k < j; ++k) {
      if (!targets[k].Valid()) continue;
      scratch_.target_from[v.num_targets] = s.pos[k];
      scratch_.targets[v.num_targets++] = targets[k];
    }
    v.others = scratch_.others;
    v.targets = scratch_.targets;
    v.target_from = scratch_.target_from;
    const uint8_t legal =
        learner_->ActionMask(v, world::LegalMoves(rows_, cols_, here, s.cdm.data(), mask_known_));
    const int net = slot_[j];
    QRow q{};
    learner_->ViewValues(std::span<const int>(&net, 1), std::span<const world::LocalView>(&v, 1),
                         nullptr, std::span<QRow>(&q, 1), {});
    targets[j] = world::Apply(here, GreedyMove(q, legal));
  }
}

void LookaheadPolicy::Resolve(State& s, const std::vector<Pos>& targets, Cost& c) {
  const size_t n = s.pos.size();
  SERT_CHECK(s.idle.size() == n);
  if (flying_.size() != n) joint_.Resize(static_cast<int>(n));
  flying_.resize(n);
  joint_.Clear();
  for (size_t j = 0; j < n; ++j) {
    flying_[j] = s.pos[j].Valid() ? 1 : 0;
    if (!flying_[j]) continue;
    const Pos t = targets[j];
    const bool inside = t.row >= 0 && t.row < rows_ && t.col >= 0 && t.col < cols_;
    if (inside) {
      joint_.Choose(static_cast<int>(j), t);
    } else {
      joint_.ChooseOffGrid(static_cast<int>(j), s.pos[j]);
    }
  }
  // The environment's rules, with the model's known obstacles as the obstacles.
  joint_.Resolve(s.cdm.data(), kObstacle, cols_, flying_, s.pos);
  for (size_t j = 0; j < n; ++j) {
    if (!flying_[j]) continue;
    if (joint_.blocked(static_cast<int>(j))) {
      ++s.idle[j];
      continue;
    }
    s.pos[j] = targets[j];
    uint8_t& cell = s.cdm[static_cast<size_t>(targets[j].row * cols_ + targets[j].col)];
    if (cell == kCovered) {
      ++c.overlaps;
      ++s.idle[j];
    } else {
      s.idle[j] = 0;
      cell = kCovered;
      --left_;
    }
  }
  ++c.steps;
  c.uncovered_sum += left_;
}

LookaheadPolicy::Cost LookaheadPolicy::Simulate(const std::vector<Pos>& forced) {
  State& s = sim_;
  s.cdm.assign(model_.cdm.begin(), model_.cdm.end());
  s.pos.assign(model_.pos.begin(), model_.pos.end());
  s.idle.assign(model_.idle.begin(), model_.idle.end());
  left_ = 0;
  for (uint8_t cell : s.cdm) left_ += cell == kUncovered ? 1 : 0;
  Cost c;
  PolicyStep(s, step_, forced, targets_);
  Resolve(s, targets_, c);
  for (int t = 1; t < horizon_ && left_ > 0 && step_ + t < max_steps_; ++t) {
    PolicyStep(s, step_ + t, none_, targets_);
    Resolve(s, targets_, c);
  }
  if (left_ == 0) return c;
  // The terminal cost: the rollout planner's greedy base policy from here to the end.
  auto& g = completion_state_;
  g.covered.resize(s.cdm.size());
  for (size_t k = 0; k < s.cdm.size(); ++k) g.covered[k] = s.cdm[k] == kCovered ? 1 : 0;
  for (size_t j = 0; j < s.pos.size(); ++j) {
    g.pos[j] = s.pos[j].Valid() ? s.pos[j].row * cols_ + s.pos[j].col : -1;
  }
  const Cost rest = completion_.Simulate(g, no_force_);
  c.steps += rest.steps;
  c.overlaps += rest.overlaps;
  c.uncovered_sum += rest.uncovered_sum;
  return c;
}

void LookaheadPolicy::Decide(const Env& env) {
  decided_step_ = env.step();
  choice_.fill(-1);
  for (auto& row : costs_) {
    for (Cost& c : row) c.steps = -1;
  }
  SetModel(env);
  const int n = env.num_uavs();
  active_ = false;
  for (int j = 0; j < n; ++j) active_ |= commanded_[static_cast<size_t>(j)];
  base_cost_ = joint_cost_ = Cost{};
  if (!active_) return;
  // forced_[j]: the target UAV j has chosen (every UAV before the one deciding). A UAV's own
  // network move is not simulated again: its simulation is its predecessor's choice.
  forced_.assign(static_cast<size_t>(n), world::kNoPos);
  Cost joint = Simulate(forced_);
  base_cost_ = joint;
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    const Pos here = model_.pos[u];
    if (!commanded_[u]) continue;
    PolicyStep(model_, step_, forced_, base_);
    const Pos base_cell = base_[u];
    const uint8_t legal = env.LegalMask(i);
    int best = -1;
    Cost best_cost;
    Pos best_cell = world::kNoPos;
    for (int m = 0; m < world::kNumMoves; ++m) {
      if (!(legal & (1u << m))) continue;
      const Pos q = world::Apply(here, static_cast<world::Move>(m));
      if (Blocked(q)) continue;
      bool breaks = false;  // the environment's rules against the moves chosen before
      for (int j = 0; j < i && !breaks; ++j) {
        const Pos t = forced_[static_cast<size_t>(j)];
        breaks = t.Valid() && (t == q || (model_.pos[static_cast<size_t>(j)] == q && t == here));
      }
      if (breaks) continue;
      Cost c;
      if (q == base_cell) {
        c = joint;
      } else {
        trial_.assign(forced_.begin(), forced_.end());
        trial_[u] = q;
        c = Simulate(trial_);
      }
      costs_[u][static_cast<size_t>(m)] = c;
      // Strictly cheaper wins; on a tie the network's own move.
      if (best < 0 || c < best_cost || (c == best_cost && q == base_cell)) {
        best = m;
        best_cost = c;
        best_cell = q;
      }
    }
    if (best < 0) continue;
    choice_[u] = best;
    forced_[u] = best_cell;
    joint = best_cost;
  }
  joint_cost_ = joint;
}

world::Move LookaheadPolicy::Act(const Env& env, int uav) {
  // The wrapped policy decides first, so that its own state follows the episode.
  const world::Move own = inner_.Act(env, uav);
  if (!env.UgvHears(uav)) return own;
  if (env.step() != decided_step_) Decide(env);
  const int chosen = choice_[static_cast<size_t>(uav)];
  if (chosen < 0) return own;
  const auto move = static_cast<world::Move>(chosen);
  if (move == own) return own;
  // Only a move the network's own mask allows on the UAV's real view.
  const uint8_t mask = inner_.ActionMaskOf(env, uav);
  if (!(mask & (1u << static_cast<int>(move)))) return own;
  ++overrides_;
  inner_.UseMove(env, uav, move);
  return move;
}

}  // namespace sert::fault
