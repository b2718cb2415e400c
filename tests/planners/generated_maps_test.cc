// The planners on generated layouts (world/map_generators.h): greedy and the rollout planner
// cover every episode of every family, at a density of 0.3 on 20 x 20 cells with 4 UAVs, and
// the lower bound holds.
#include <gtest/gtest.h>

#include "sert/planners/greedy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/world.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

TEST(GeneratedMaps, GreedyAndRolloutCoverEveryFamily) {
  for (const char* generator : {"rooms", "offices", "shelves", "blocks", "caves"}) {
    auto world = world::World::Make(testutil::GeneratedGrid(generator, 20, 4, 0.3, 20000));
    world::Env env(world);
    GreedyPolicy greedy;
    GreedyRolloutPolicy rollout;
    for (int k = 0; k < 4; ++k) {
      const uint64_t seed = EpisodeSeed(21, k);
      for (world::Policy* p :
           {static_cast<world::Policy*>(&greedy), static_cast<world::Policy*>(&rollout)}) {
        const world::EpisodeMetrics m = RunEpisode(env, *p, seed);
        EXPECT_TRUE(m.success) << generator << " " << p->Name() << " episode " << k;
        EXPECT_GE(m.steps, m.lb_steps) << generator;
      }
    }
  }
}

}  // namespace
}  // namespace sert::planners
