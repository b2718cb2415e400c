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
  flown_.Clear();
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
  ExactRequest request = flown_.Begin(env);
  // The UGV's map: what it knows to be blocked, covered, and (optimistically) free.
  belief_ = world::GridMap(env.rows(), env.cols());
  std::vector<int> covered;
  const uint8_t* cdm = env.ugv_cdm();
  for (int k = 0; k < belief_.size(); ++k) {
    if (cdm[k] == kObstacle) belief_.SetBlocked(belief_.At(k), true);
    if (cdm[k] == kCovered) covered.push_back(k);
  }
  known_obstacles_ = KnownObstacles(env);
  request.truth = &belief_;
  request.covered = covered;
  request.planner = "optimal-online";
  flown_.Solved(search_.Solve(request));
  ++solves_;
}

bool OnlineOptimalPolicy::OnPlan(const world::Env& env) const {
  if (!flown_.SameUavs(env)) return false;
  if (KnownObstacles(env) != known_obstacles_) return false;  // the map changed
  const int t = flown_.Elapsed(env);
  if (t >= flown_.plan().steps) return false;  // plan done with the episode still on: cells left
  return flown_.WherePlanned(env, t);
}

world::Move OnlineOptimalPolicy::Act(const world::Env& env, int uav) {
  if (env.step() != checked_step_) {
    if (!OnPlan(env)) Solve(env);
    checked_step_ = env.step();
  }
  flown_.IndexOf(uav);  // checks that the plan moves it
  const uint8_t legal = env.LegalMask(uav);
  const int t = flown_.Elapsed(env);
  if (t < flown_.plan().steps) {
    const world::Move move = flown_.MoveAt(uav, t);
    if ((legal & (1u << static_cast<int>(move))) != 0) return move;
  }
  // Nothing left on the UGV's map that these UAVs can cover: any legal move.
  return FirstLegalMove(legal);
}

}  // namespace sert::planners
