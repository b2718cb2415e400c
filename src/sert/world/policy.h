// The Policy interface every runner drives (DESIGN.md §1): the planners of `planners/` and
// the learned policies of `agents/` alike. It lives in `world` because it needs only the
// environment's public state, and so that the planners (a lower layer than `agents`) can
// implement it. A runner calls BeginEpisode after Env::Reset, then each step Act for every
// alive UAV in index order (Env::Choose in between, so earlier targets are visible), then
// Env::Step and EndStep.
#pragma once

#include <cstdint>
#include <string>

#include "sert/world/env.h"

namespace sert::world {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string Name() const = 0;
  // Called after env.Reset(seed); `seed` seeds the policy's own random choices.
  virtual void BeginEpisode(const Env& env, uint64_t seed) {
    (void)env;
    (void)seed;
  }
  // UAV `uav`'s move in the current decision phase; must be legal (env.LegalMask).
  virtual Move Act(const Env& env, int uav) = 0;
  // Called after env.Step().
  virtual void EndStep(const Env& env) { (void)env; }
};

}  // namespace sert::world
