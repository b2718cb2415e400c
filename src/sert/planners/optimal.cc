// The exact reference planner (see optimal.h).
#include "sert/planners/optimal.h"

#include "sert/core/error.h"

namespace sert::planners {

void OptimalPolicy::BeginEpisode(const world::Env& env, uint64_t seed) {
  (void)seed;  // nothing is random
  checked_step_ = -1;
  flown_.Clear();
  if (!env.done()) {
    Solve(env);
    checked_step_ = env.step();
  }
}

void OptimalPolicy::Solve(const world::Env& env) {
  ExactRequest request = flown_.Begin(env);
  std::vector<int> covered;
  const world::GridMap& truth = env.truth();
  for (int k = 0; k < truth.size(); ++k) {
    if (env.Covered(truth.At(k))) covered.push_back(k);
  }
  request.truth = &truth;
  request.covered = covered;
  flown_.Solved(search_.Solve(request));
}

bool OptimalPolicy::OnPlan(const world::Env& env) const {
  if (!flown_.SameUavs(env)) return false;
  // The same UAVs: the environment must have moved them as the model did.
  const int t = flown_.Elapsed(env);
  if (t > flown_.plan().steps) return true;  // plan done
  SERT_CHECK(flown_.WherePlanned(env, t));
  return true;
}

world::Move OptimalPolicy::Act(const world::Env& env, int uav) {
  if (env.step() != checked_step_) {
    if (!OnPlan(env)) Solve(env);
    checked_step_ = env.step();
  }
  flown_.IndexOf(uav);  // checks that the plan moves it
  const uint8_t legal = env.LegalMask(uav);
  const int t = flown_.Elapsed(env);
  // Nothing left that these UAVs can cover: any legal move.
  if (t >= flown_.plan().steps) return FirstLegalMove(legal);
  const world::Move move = flown_.MoveAt(uav, t);
  SERT_CHECK((legal & (1u << static_cast<int>(move))) != 0);
  return move;
}

}  // namespace sert::planners
