// `rollout-latency`: the multi-agent rollout ranked by the cells' latency (greedy_rollout.h).
// Its rank is the documented discounted sum, its choice is never worse in the model than the base
// policy's under that rank, and on generated obstacle-dense layouts it covers every episode in
// fewer steps than greedy and than `rollout`, which ranks by the finishing time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sert/planners/greedy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/world.h"
#include "common/test_helpers.h"
#include "test_util.h"

namespace sert::planners {
namespace {

using State = GreedyRolloutPolicy::State;
using Objective = GreedyRolloutPolicy::Objective;

// A fresh layout of `generator` per episode, density 0.25, on `side` x `side` cells.
world::ScenarioConfig Generated(const char* generator, int side, int uavs) {
  return testutil::GeneratedGrid(generator, side, uavs, 0.25, 20000);
}

TEST(RolloutLatency, FactoryKnowsIt) {
  auto world = world::World::Make(test::PresetConfig("paper-small"));
  EXPECT_EQ(MakePlanner("rollout-latency", *world)->Name(), "rollout-latency");
  const auto& names = PlannerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "rollout-latency"), names.end());
}

TEST(RolloutLatency, ItsRankIsTheDiscountedLatencyAndTheOverlaps) {
  GreedyRolloutPolicy finish;
  GreedyRolloutPolicy latency(Objective::kLatency);
  // A corridor of 5 cells, one wall-free: the UAV at the left end.
  for (GreedyRolloutPolicy* p : {&finish, &latency}) p->SetModel(1, 5, {0, 0, 0, 0, 0}, 100);
  const State s{{1, 0, 0, 0, 0}, {0}};
  const auto f = finish.Simulate(s, {-1});
  const auto l = latency.Simulate(s, {-1});
  EXPECT_EQ(f.rank, 0);
  EXPECT_EQ(l.steps, 4);
  EXPECT_EQ(l.uncovered_sum, 3 + 2 + 1 + 0);
  // Uncovered after each step: 3, 2, 1, 0, discounted by 0.95 per step.
  EXPECT_DOUBLE_EQ(l.discounted_latency, 3 + 0.95 * 2 + 0.95 * 0.95 * 1);
  EXPECT_EQ(l.rank, std::llround(4000 * l.discounted_latency));
  const State back{{0, 0, 1, 0, 0}, {2}};  // left first: two cells, then back over two
  const auto turn = latency.Simulate(back, {1});
  EXPECT_EQ(turn.overlaps, 2);
  EXPECT_EQ(turn.rank, std::llround(4000 * turn.discounted_latency) + 2000);
  // From the middle of a corridor with two cells to cover on the left and three on the right,
  // both ways finish in 9 steps; the cells wait less when the larger side goes first, and the
  // rank orders them so (the finishing time alone cannot tell them apart).
  finish.SetModel(1, 7, std::vector<uint8_t>(7, 0), 100);
  latency.SetModel(1, 7, std::vector<uint8_t>(7, 0), 100);
  const State m{{0, 0, 1, 1, 0, 0, 0}, {3}};
  const auto left_first = latency.Simulate(m, {2});
  const auto right_first = latency.Simulate(m, {4});
  EXPECT_EQ(left_first.steps, 9);
  EXPECT_EQ(right_first.steps, 9);
  EXPECT_EQ(left_first.uncovered_sum, 5 + 4 + 3 + 3 + 3 + 3 + 2 + 1 + 0);
  EXPECT_EQ(right_first.uncovered_sum, 4 + 3 + 2 + 2 + 2 + 2 + 2 + 1 + 0);
  EXPECT_TRUE(right_first < left_first);
  EXPECT_EQ(finish.Simulate(m, {2}).steps, finish.Simulate(m, {4}).steps);
}

TEST(RolloutLatency, ItsChoiceIsNeverWorseInTheModelThanTheBasePolicy) {
  auto world = world::World::Make(Generated("rooms", 15, 3));
  world::Env env(world);
  GreedyRolloutPolicy rollout(Objective::kLatency);
  int better = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = EpisodeSeed(11, k);
    env.Reset(seed);
    rollout.BeginEpisode(env, PolicySeed(seed));
    while (!env.done()) {
      // While more cells that are free in truth (so reachable in the model) are uncovered than
      // the UAVs can claim (a goal and a next cell each), no UAV stays in the base policy, so
      // its move is among those tried. (Later a UAV may have to move where the base stays.)
      int open = 0;
      for (int c = 0; c < env.rows() * env.cols(); ++c) {
        open += !env.truth().BlockedAt(c) &&
                        env.ugv_cdm()[c] == static_cast<uint8_t>(world::Cell::kUncovered)
                    ? 1
                    : 0;
      }
      for (int i = 0; i < env.num_uavs(); ++i) {
        if (env.alive(i)) env.Choose(i, rollout.Act(env, i));
      }
      if (open > 2 * env.num_uavs()) {
        EXPECT_LE(rollout.joint_cost().rank, rollout.base_cost().rank) << "step " << env.step();
        better += rollout.joint_cost().rank < rollout.base_cost().rank ? 1 : 0;
      }
      env.Step();
    }
  }
  EXPECT_GT(better, 0);
}

TEST(RolloutLatency, DenseLayoutsAreCoveredSoonerThanByGreedyAndByRollout) {
  // docs/results/layouts: on 15 x 15 layouts at density 0.25 with 5 UAVs, rollout is slower
  // than greedy on rooms and offices; rollout-latency is faster than both on every family.
  for (const char* generator : {"rooms", "offices", "shelves", "blocks", "caves"}) {
    auto world = world::World::Make(Generated(generator, 15, 5));
    world::Env env(world);
    GreedyPolicy greedy;
    GreedyRolloutPolicy finish;
    GreedyRolloutPolicy latency(Objective::kLatency);
    long long g = 0, f = 0, l = 0;
    for (int k = 0; k < 12; ++k) {
      const uint64_t seed = EpisodeSeed(5, k);
      const EpisodeMetrics ml = RunEpisode(env, latency, seed);
      ASSERT_TRUE(ml.success) << generator << " episode " << k;
      l += ml.steps;
      g += RunEpisode(env, greedy, seed).steps;
      f += RunEpisode(env, finish, seed).steps;
    }
    EXPECT_LT(l, g) << generator;
    EXPECT_LT(l, f) << generator;
  }
}

}  // namespace
}  // namespace sert::planners
