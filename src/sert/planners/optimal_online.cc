// The exact planner on what the fleet knows, replanned (see optimal_online.h).
#include "sert/planners/optimal_online.h"

#include <algorithm>

#include "sert/core/error.h"

namespace sert::planners {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(world::Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(world::Cell::kObstacle);
}  // namespace

void OnlineOptimalPolicy::BeginEpisode(const world::Env& env, uint64_t seed) {
  (void)seed;  // nothing is random
  checked_step_ = -1;
  solves_ = 0;
  uavs_.clear();
  plan_ = ExactPlan{};
  if (!env.done()) {
    Solve(env);
    checked_step_ = env.step();
  }
}

int OnlineOptimalPolicy::KnownObstacles(const world::Env& env) const {
  const uint8_t* cdm = env.ugv_cdm();
  const int cells = env.rows() * env.cols();
  return static_cast<int>(std::count(cdm, cdm + cells, kObstacle));
}

void OnlineOptimalPolicy::Solve(const world::Env& env) {
  uavs_.clear();
  std::vector<world::Pos> positions;
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    uavs_.push_back(i);
    positions.push_back(env.pos(i));
  }
  // The UGV's map: what it knows to be blocked, covered, and (optimistically) free.
  belief_ = world::GridMap(env.rows(), env.cols());
  std::vector<int> covered;
  const uint8_t* cdm = env.ugv_cdm();
  for (int k = 0; k < belief_.size(); ++k) {
    if (cdm[k] == kObstacle) belief_.SetBlocked(belief_.At(k), true);
    if (cdm[k] == kCovered) covered.push_back(k);
  }
  known_obstacles_ = KnownObstacles(env);
  const auto& cfg = env.world().config();
  ExactRequest request;
  request.truth = &belief_;
  request.positions = positions;
  request.covered = covered;
  request.mask_obstacle_moves = cfg.rules.mask_known_obstacles && cfg.fleet.sense_radius >= 1;
  request.max_steps = env.world().max_steps() - env.step();
  request.planner = "optimal-online";
  start_ = env.step();
  start_positions_ = positions;
  plan_ = search_.Solve(request);
  ++solves_;
}

bool OnlineOptimalPolicy::OnPlan(const world::Env& env) const {
  size_t k = 0;
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    if (k == uavs_.size() || uavs_[k] != i) return false;
    ++k;
  }
  if (k != uavs_.size()) return false;
  if (KnownObstacles(env) != known_obstacles_) return false;  // the map changed
  const int t = env.step() - start_;
  if (t >= plan_.steps) return false;  // plan done with the episode still on: cells left
  const auto n = uavs_.size();
  for (size_t j = 0; j < n; ++j) {
    const world::Pos want =
        t == 0 ? start_positions_[j] : plan_.positions[static_cast<size_t>(t - 1) * n + j];
    if (env.pos(uavs_[j]) != want) return false;
  }
  return true;
}

world::Move OnlineOptimalPolicy::Act(const world::Env& env, int uav) {
  if (env.step() != checked_step_) {
    if (!OnPlan(env)) Solve(env);
    checked_step_ = env.step();
  }
  const auto it = std::find(uavs_.begin(), uavs_.end(), uav);
  SERT_CHECK(it != uavs_.end());
  const auto j = static_cast<size_t>(it - uavs_.begin());
  const uint8_t legal = env.LegalMask(uav);
  const int t = env.step() - start_;
  if (t < plan_.steps) {
    const world::Move move = plan_.moves[static_cast<size_t>(t) * uavs_.size() + j];
    if ((legal & (1u << static_cast<int>(move))) != 0) return move;
  }
  // Nothing left on the UGV's map that these UAVs can cover: any legal move.
  for (const world::Move m : world::kAllMoves) {
    if ((legal & (1u << static_cast<int>(m))) != 0) return m;
  }
  SERT_CHECK(false);
  return world::Move::kUp;
}

}  // namespace sert::planners
