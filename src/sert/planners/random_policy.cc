// Random planner (see random_policy.h).
#include "sert/planners/random_policy.h"

namespace sert::planners {

void RandomPolicy::BeginEpisode(const world::Env& env, uint64_t seed) {
  (void)env;
  rng_.Seed(seed);
}

world::Move RandomPolicy::Act(const world::Env& env, int uav) {
  const uint8_t mask = env.LegalMask(uav);
  world::Move legal[world::kNumMoves];
  uint32_t n = 0;
  for (world::Move m : world::kAllMoves) {
    if ((mask & (1u << static_cast<int>(m))) != 0) legal[n++] = m;
  }
  // A UAV with no legal move (1x1 grid) is reported by Env::Choose.
  return n > 0 ? legal[rng_.UniformInt(n)] : world::Move::kUp;
}

}  // namespace sert::planners
