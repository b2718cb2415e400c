// Random planner: each UAV takes a move drawn uniformly from its legal moves (Env::LegalMask),
// seeded by the episode's policy seed. The floor every other planner should beat.
//
// Parameters: none.
#pragma once

#include <string>

#include "sert/core/rng.h"
#include "sert/world/policy.h"

namespace sert::planners {

class RandomPolicy : public world::Policy {
 public:
  std::string Name() const override { return "random"; }
  void BeginEpisode(const world::Env& env, uint64_t seed) override;
  world::Move Act(const world::Env& env, int uav) override;

 private:
  Rng rng_;
};

}  // namespace sert::planners
