// The exact reference planner `optimal`: optima proved by hand on tiny maps (comments give the
// proofs), a collision rule that makes the optimum longer than the collision-free one,
// lower bound <= collision-free optimum <= optimal <= greedy on seeded paper-small episodes,
// determinism,
// replanning after failures, and the one-line errors (size limit, trapped fleets).
#include "sert/planners/optimal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>

#include "sert/core/error.h"
#include "sert/planners/greedy.h"
#include "sert/planners/lower_bound.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "test_util.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using ::testing::HasSubstr;
using world::Env;
using world::Move;
using world::ScenarioConfig;
using world::World;

using testutil::ErrorOf;

// Runs one episode with the optimal planner and checks that the environment's coverage time
// is the planned optimum.
EpisodeMetrics RunOptimal(const std::shared_ptr<const World>& world, OptimalPolicy& policy,
                          uint64_t seed = 1) {
  Env env(world);
  const EpisodeMetrics m = RunEpisode(env, policy, seed);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.steps, policy.plan().steps);
  EXPECT_DOUBLE_EQ(m.coverage_time_s, policy.plan().steps * world->dt_s());
  return m;
}

TEST(Optimal, CorridorFromTheSecondCellTakesFourSteps) {
  // .U..  Both ends must be visited. Going left first reaches column 0 after 1 step and
  // column 3 three steps later: 4. Going right first: 2 + 3 = 5. The lower bound is only
  // max(ceil(3 / 1), 2) = 3.
  auto world = test::TextMapWorld("corridor.txt", ".U..\n");
  OptimalPolicy policy;
  const EpisodeMetrics m = RunOptimal(world, policy);
  EXPECT_EQ(m.steps, 4);
  EXPECT_EQ(m.lb_steps, 3);
  EXPECT_EQ(policy.plan().moves,
            (std::vector<Move>{Move::kLeft, Move::kRight, Move::kRight, Move::kRight}));
  EXPECT_EQ(m.overlap_cells, 1);  // back through the start
}

TEST(Optimal, CorridorFromAnEndTakesThreeSteps) {
  auto world = test::TextMapWorld("corridor_end.txt", "U...\n");
  OptimalPolicy policy;
  EXPECT_EQ(RunOptimal(world, policy).steps, 3);  // 3 cells, one a step
}

TEST(Optimal, TwoByTwoWithTwoUavsTakesOneStep) {
  // U.  Each UAV steps into a different free cell: right and left (or down and up); the
  // .U  same target for both would block them.
  auto world = test::TextMapWorld("two.txt", "U.\n.U\n");
  OptimalPolicy policy;
  const EpisodeMetrics m = RunOptimal(world, policy);
  EXPECT_EQ(m.steps, 1);
  const auto& mv = policy.plan().moves;
  ASSERT_EQ(mv.size(), 2u);
  EXPECT_TRUE((mv[0] == Move::kRight && mv[1] == Move::kLeft) ||
              (mv[0] == Move::kDown && mv[1] == Move::kUp));
  EXPECT_EQ(m.collisions_uav + m.collisions_obstacle, 0);
}

// #U##  Two UAVs in dead ends next to the junction (1,1); two arms of two cells each.
// U...  Without collisions both enter the junction at step 1 and split: 3 steps (the lower
// #.##  bound: ceil(5 / 2) = 3, and each arm's end is 3 steps from both UAVs). Under the rules
// #.##  a common target blocks both, so one UAV waits (bumps into an obstacle) at step 1;
//       both ends are covered by step 3 only if both UAVs are on the junction at step 1.
//       A trapped start layout (world/start_layout.h): the world refuses it.
constexpr const char* kJunction = "#U##\nU...\n#.##\n#.##\n";

TEST(Optimal, CommonTargetRuleMakesTheJunctionTakeFourSteps) {
  // The world refuses these fixed starts (no first move without a collision:
  // world/start_layout.h), but the exact search on the map shows what the rule costs.
  const world::GridMap map = world::ParseMap(kJunction, "junction");
  ExactRequest req;
  req.truth = &map;
  req.positions = map.starts();
  req.max_steps = 100;
  const ExactPlan plan = ExactSearch().Solve(req);
  EXPECT_EQ(plan.steps, 4);
  // The wait: at step 1 one UAV stays where it is (it bumps into an obstacle).
  ASSERT_GE(plan.positions.size(), 2u);
  EXPECT_TRUE(plan.positions[0] == map.starts()[0] || plan.positions[1] == map.starts()[1]);
  // The search without the collision rules finds the 3 steps.
  req.uav_collisions = false;
  EXPECT_EQ(ExactSearch().Solve(req).steps, 3);
}

TEST(Optimal, TrappedFleetIsRefusedWhenTheWorldIsBuilt) {
  // Each UAV's only free move is into the junction: both move there every step and are
  // blocked every step (with known obstacles masked they cannot even bump into a wall).
  for (const bool masked : {false, true}) {
    EXPECT_THAT(ErrorOf([&] { test::TextMapWorld("junction.txt", kJunction, 1, masked); }),
                HasSubstr("admit no first move without a collision"));
  }
  // U.U: both UAVs can only move into the middle.
  EXPECT_THAT(ErrorOf([&] { test::TextMapWorld("head_on.txt", "U.U\n"); }),
              HasSubstr("admit no first move without a collision"));
  // The exact search itself still names such a fleet.
  const world::GridMap corridor = world::ParseMap("U.U\n", "head on");
  ExactRequest req;
  req.truth = &corridor;
  req.positions = corridor.starts();
  req.max_steps = 100;
  EXPECT_THAT(ErrorOf([&] { ExactSearch().Solve(req); }), HasSubstr("trap the fleet"));
}

TEST(Optimal, NoPlanWithinTheEnduranceIsAnInputError) {
  const std::string path = test::WriteTempFile("long.txt", "U.....\n");
  ScenarioConfig cfg = test::MapScenario(path, 1);
  cfg.fleet.endurance_s = 40;  // 4 steps of 10 s; 5 are needed
  Env env(World::Make(cfg));
  OptimalPolicy policy;
  EXPECT_THAT(ErrorOf([&] { RunEpisode(env, policy, 1); }),
              HasSubstr("no joint plan that covers the 6 reachable cells within 4 steps (the "
                        "endurance)"));
}

TEST(Optimal, AlreadyCoveredMapNeedsNoMove) {
  auto world = test::TextMapWorld("full.txt", "UU\n");
  OptimalPolicy policy;
  Env env(world);
  const EpisodeMetrics m = RunEpisode(env, policy, 1);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.steps, 0);
}

TEST(Optimal, SizeLimitIsAnInputError) {
  // 6 x 6 open, 3 UAVs: 36 x 3 = 108 > kMaxExactCellsTimesUavs.
  static_assert(36 * 3 > kMaxExactCellsTimesUavs);
  auto world = World::Make(test::RandomScenario(6, 6, 0, 3));
  auto policy = MakePlanner("optimal", *world);
  Env env(world);
  EXPECT_THAT(ErrorOf([&] { RunEpisode(env, *policy, 1); }),
              HasSubstr(fmt::format("free cells x UAVs <= {} and {} UAVs; this episode has 36 "
                                    "reachable free cells x 3 UAVs = 108",
                                    kMaxExactCellsTimesUavs, kMaxExactUavs)));
}

TEST(Optimal, FactoryKnowsIt) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  EXPECT_EQ(MakePlanner("optimal", *world)->Name(), "optimal");
  const auto& names = PlannerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "optimal"), names.end());
}

TEST(Optimal, PaperSmallBetweenLowerBoundAndGreedy) {
  // Same episode seeds for both planners: the same map, obstacle and starts.
  auto world = World::Make(test::PresetConfig("paper-small"));
  Env env(world);
  OptimalPolicy optimal;
  GreedyPolicy greedy;
  ExactSearch relaxation;
  std::map<int, int> histogram;
  for (int k = 0; k < 60; ++k) {
    const uint64_t seed = EpisodeSeed(7, k);
    const EpisodeMetrics g = RunEpisode(env, greedy, seed);
    const EpisodeMetrics o = RunEpisode(env, optimal, seed);
    SCOPED_TRACE(::testing::Message() << "episode " << k << " on\n" << env.truth().ToAscii());
    ASSERT_TRUE(o.success);
    EXPECT_EQ(o.steps, optimal.plan().steps);
    EXPECT_GE(o.steps, o.lb_steps);
    EXPECT_GE(optimal.plan().first_bound, o.lb_steps);  // the heuristic is at least the bound
    ExactRequest relaxed;
    relaxed.truth = &env.truth();
    relaxed.positions = env.starts();
    relaxed.max_steps = world->max_steps();
    relaxed.uav_collisions = false;
    EXPECT_LE(relaxation.Solve(relaxed).steps, o.steps);
    if (g.success) {
      EXPECT_LE(o.coverage_time_s, g.coverage_time_s);
    }
    // Each UAV-step covers a new cell, overlaps or waits (is blocked).
    EXPECT_EQ(2 * o.steps,
              o.cells_to_cover - 2 + o.overlap_cells + o.collisions_uav + o.collisions_obstacle);
    ++histogram[o.steps];
  }
  // 24 free cells and 2 UAVs: at least 11 steps; the collision-free optimum takes 11-13.
  EXPECT_GE(histogram.begin()->first, 11);
  EXPECT_LE(histogram.rbegin()->first, 13);
}

TEST(Optimal, Deterministic) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  Env env(world);
  OptimalPolicy a;
  OptimalPolicy b;
  for (int k = 0; k < 5; ++k) {
    const uint64_t seed = EpisodeSeed(3, k);
    RunEpisode(env, a, seed);
    const ExactPlan first = a.plan();
    RunEpisode(env, b, EpisodeSeed(3, 4 - k));  // b's table holds other episodes
    RunEpisode(env, b, seed);
    EXPECT_EQ(first.moves, b.plan().moves);
    EXPECT_EQ(first.steps, b.plan().steps);
    EXPECT_EQ(first.expanded, b.plan().expanded);
  }
}

TEST(Optimal, SolvesAgainAfterAFailure) {
  // paper-fig15: 3 UAVs; UAV 2 fails after 3 new cells, UAV 1 after 8 (when its plan gives
  // it that many).
  ScenarioConfig cfg = test::PresetConfig("paper-fig15");
  auto world = World::Make(cfg);
  Env env(world);
  OptimalPolicy policy;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = EpisodeSeed(5, k);
    const EpisodeMetrics m = RunEpisode(env, policy, seed);
    EXPECT_TRUE(m.success);
    // UAV 2 fails first (by step 3; UAV 1 needs 8 cells), and the planner solves again for
    // the UAVs left (a failure at the last step ends the episode without a new plan).
    ASSERT_GE(m.uavs_failed, 1);
    EXPECT_FALSE(env.alive(2));
    EXPECT_GT(policy.plan_start(), 0);
    EXPECT_EQ(std::count(policy.plan_uavs().begin(), policy.plan_uavs().end(), 2), 0);
    EXPECT_EQ(policy.plan_uavs().front(), 0);
    EXPECT_EQ(m.steps, policy.plan_start() + policy.plan().steps);
    EXPECT_GE(m.steps, m.lb_steps);
  }
}

}  // namespace
}  // namespace sert::planners
