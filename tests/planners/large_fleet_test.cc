// Fleets of up to world::kMaxUavs UAVs: greedy, boustrophedon (past its exhaustive strip
// assignment) and both rollout planners cover every episode with 16 UAVs, greedy with 64; the
// lower bound holds (a fleet past the limit is refused when the config is read:
// tests/world/scenario_test.cc).
#include <gtest/gtest.h>

#include "sert/planners/boustrophedon.h"
#include "sert/planners/greedy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/world.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

// An open grid of `side` x `side` cells with 3 random obstacles.
world::ScenarioConfig Open(int side, int uavs) {
  world::ScenarioConfig cfg = testutil::SquareGrid(side, uavs, 40000);
  cfg.map.obstacles = 3;
  return cfg;
}

TEST(LargeFleet, EveryPlannerCoversWithSixteenUavs) {
  auto world = world::World::Make(Open(16, 16));
  world::Env env(world);
  GreedyPolicy greedy;
  BoustrophedonPolicy boustrophedon;
  GreedyRolloutPolicy rollout;
  GreedyRolloutPolicy latency(GreedyRolloutPolicy::Objective::kLatency);
  for (world::Policy* p :
       std::initializer_list<world::Policy*>{&greedy, &boustrophedon, &rollout, &latency}) {
    for (int k = 0; k < 2; ++k) {
      const EpisodeMetrics m = RunEpisode(env, *p, EpisodeSeed(3, k));
      EXPECT_TRUE(m.success) << p->Name() << " episode " << k;
      EXPECT_GE(m.steps, m.lb_steps) << p->Name();
    }
  }
}

TEST(LargeFleet, GreedyCoversWithSixtyFourUavs) {
  auto world = world::World::Make(Open(30, world::kMaxUavs));
  EXPECT_EQ(world->num_uavs(), 64);
  world::Env env(world);
  GreedyPolicy greedy;
  const EpisodeMetrics m = RunEpisode(env, greedy, EpisodeSeed(4, 0));
  EXPECT_TRUE(m.success);
  EXPECT_GE(m.steps, m.lb_steps);
}

}  // namespace
}  // namespace sert::planners
