// The multi-agent rollout over greedy, `rollout`: its simulation model (base policy, costs,
// the step limit), blind to obstacles nobody has sensed, never worse than its own base policy
// in the model, and on seeded episodes of paper-small and paper-large faster than greedy with
// every episode covered; deterministic.
#include "sert/planners/greedy_rollout.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "sert/planners/greedy.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "common/test_helpers.h"
#include "test_util.h"

namespace sert::planners {
namespace {

using world::Env;
using world::World;
using State = GreedyRolloutPolicy::State;

std::shared_ptr<const World> RolloutMapWorld(const std::string& name, const std::string& text,
                                             int uavs = 1) {
  const std::string path = test::WriteTempFile(name, text);
  return World::Make(test::MapScenario(path, uavs));
}

TEST(GreedyRollout, FactoryKnowsIt) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  EXPECT_EQ(MakePlanner("rollout", *world)->Name(), "rollout");
  const auto& names = PlannerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "rollout"), names.end());
  EXPECT_FALSE(UsesExactSearch("rollout"));
}

TEST(GreedyRollout, TheBasePolicyHeadsForTheNearestUncoveredCellAndClaimsIt) {
  // A 1 x 5 corridor, UAVs at both ends of the covered middle: each heads outwards; a UAV
  // with nothing reachable left stays.
  GreedyRolloutPolicy p;
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 100);
  State s{{0, 1, 1, 1, 0}, {1, 3}};
  std::vector<int> next;
  p.BaseStep(s, {-1, -1}, next);
  EXPECT_EQ(next, (std::vector<int>{0, 4}));
  // Both next to the one uncovered cell 0: the first claims it, the second stays (its only
  // other target is claimed).
  State t{{0, 1, 1, 1, 1}, {1, 2}};
  p.BaseStep(t, {-1, -1}, next);
  EXPECT_EQ(next[0], 0);
  EXPECT_EQ(next[1], 2);
  // A forced move is taken as given and its cell claimed.
  p.BaseStep(s, {2, -1}, next);
  EXPECT_EQ(next, (std::vector<int>{2, 4}));
}

TEST(GreedyRollout, SimulationCostsCountStepsOverlapsAndTheStepLimit) {
  GreedyRolloutPolicy p;
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 100);
  // One UAV at the left end of an uncovered corridor: 4 steps, no overlap.
  const State s{{1, 0, 0, 0, 0}, {0}};
  const auto straight = p.Simulate(s, {-1});
  EXPECT_EQ(straight.steps, 4);
  EXPECT_EQ(straight.overlaps, 0);
  EXPECT_EQ(straight.uncovered_sum, 3 + 2 + 1 + 0);
  // From the middle: going left first costs the way back over covered cells.
  const State m{{0, 0, 1, 0, 0}, {2}};
  const auto left = p.Simulate(m, {1});
  EXPECT_EQ(left.steps, 6);
  EXPECT_EQ(left.overlaps, 2);
  // A blocked cell is never entered and a walled-off cell never waited for.
  p.SetModel(1, 5, {0, 0, 1, 0, 0}, 100);
  const auto walled = p.Simulate(State{{1, 0, 0, 0, 0}, {0}}, {-1});
  EXPECT_EQ(walled.steps, 1);
  // Past the step limit with cells left: ranked after any finished simulation.
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 2);
  const auto cut = p.Simulate(s, {-1});
  EXPECT_EQ(cut.steps, 2 + 2);
  const auto done = p.Simulate(State{{1, 1, 1, 0, 0}, {2}}, {-1});
  EXPECT_EQ(done.steps, 2);
  EXPECT_TRUE(done < cut);
}

TEST(GreedyRollout, ItsChoiceIsNeverWorseInTheModelThanTheBasePolicy) {
  // At every step of seeded paper-large episodes, the joint move chosen finishes no later in
  // the model than the base policy's, and at least once sooner. (Overlaps may be more: a UAV
  // with nothing left to claim stays in the base policy, but the environment has no stay.)
  auto world = World::Make(test::PresetConfig("paper-large"));
  Env env(world);
  GreedyRolloutPolicy rollout;
  int better = 0, steps = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = EpisodeSeed(11, k);
    env.Reset(seed);
    rollout.BeginEpisode(env, PolicySeed(seed));
    while (!env.done()) {
      for (int i = 0; i < env.num_uavs(); ++i) {
        if (env.alive(i)) env.Choose(i, rollout.Act(env, i));
      }
      const auto base = rollout.base_cost();
      const auto joint = rollout.joint_cost();
      EXPECT_LE(joint.steps, base.steps)
          << "episode " << k << " step " << env.step() << ": " << joint.steps
          << " steps against the base's " << base.steps;
      better += joint.steps < base.steps ? 1 : 0;
      ++steps;
      env.Step();
    }
  }
  EXPECT_GT(better, 0) << steps << " steps";
}

TEST(GreedyRollout, AnObstacleNobodySensedDoesNotChangeItsFirstMove) {
  auto open = RolloutMapWorld("ro_far_open.txt", "U.....\n......\n");
  auto walled = RolloutMapWorld("ro_far_wall.txt", "U.....\n.....#\n");
  Env a(open);
  Env b(walled);
  a.Reset(1);
  b.Reset(1);
  GreedyRolloutPolicy pa;
  GreedyRolloutPolicy pb;
  pa.BeginEpisode(a, 1);
  pb.BeginEpisode(b, 1);
  EXPECT_EQ(pa.Act(a, 0), pb.Act(b, 0));
  EXPECT_TRUE(RunEpisode(b, pb, 1).success);
}

TEST(GreedyRollout, SeededEpisodesAreCoveredFasterThanByGreedy) {
  // Measured (README "Classical planners"): 118.5 s against greedy's 130.6 s on paper-small,
  // 488.3 s against 569.5 s on paper-large. Here: every episode covered, and fewer steps in
  // total than greedy on the same episodes.
  for (const char* preset : {"paper-small", "paper-large"}) {
    auto world = World::Make(test::PresetConfig(preset));
    Env env(world);
    GreedyRolloutPolicy rollout;
    GreedyPolicy greedy;
    int rollout_steps = 0, greedy_steps = 0;
    for (int k = 0; k < 10; ++k) {
      const uint64_t seed = EpisodeSeed(5, k);
      const EpisodeMetrics r = RunEpisode(env, rollout, seed);
      const EpisodeMetrics g = RunEpisode(env, greedy, seed);
      ASSERT_TRUE(r.success) << preset << " episode " << k;
      EXPECT_GE(r.steps, r.lb_steps);
      rollout_steps += r.steps;
      greedy_steps += g.steps;
    }
    EXPECT_LT(rollout_steps, greedy_steps) << preset;
  }
}

TEST(GreedyRollout, Deterministic) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  Env env(world);
  GreedyRolloutPolicy a;
  GreedyRolloutPolicy b;
  for (int k = 0; k < 5; ++k) {
    const uint64_t seed = EpisodeSeed(3, k);
    const EpisodeMetrics ma = RunEpisode(env, a, seed);
    RunEpisode(env, b, EpisodeSeed(3, 4 - k));
    const EpisodeMetrics mb = RunEpisode(env, b, seed);
    EXPECT_EQ(ma.steps, mb.steps);
    EXPECT_EQ(ma.overlap_cells, mb.overlap_cells);
  }
}

}  // namespace
}  // namespace sert::planners
