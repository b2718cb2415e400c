// The greedy frontier planner: full coverage on connected maps without faults (open areas,
// the paper presets, every small-enough shared map), under failures and comm loss, and the
// coordination rules (reservation, no moves onto earlier targets).
#include "sert/planners/greedy.h"

#include <gtest/gtest.h>

#include "sert/planners/lower_bound.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "test_util.h"

namespace sert::planners {
namespace {

using test::MapScenario;
using test::PresetConfig;
using test::SharedMap;
using world::Env;
using world::ScenarioConfig;
using world::World;

// Runs `episodes` greedy episodes and expects success and a valid lower bound in each.
void ExpectGreedyCovers(const ScenarioConfig& cfg, int episodes, uint64_t run_seed) {
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  for (int k = 0; k < episodes; ++k) {
    const uint64_t seed = EpisodeSeed(run_seed, k);
    const EpisodeMetrics m = RunEpisode(env, greedy, seed);
    ASSERT_TRUE(m.success) << "episode " << k << " (seed " << seed << "): covered "
                           << m.covered_cells << " of " << m.cells_to_cover << " in " << m.steps
                           << " steps";
    EXPECT_EQ(m.covered_cells, m.cells_to_cover);
    EXPECT_GE(m.steps, m.lb_steps);
    EXPECT_GE(m.lb_gap, 0.0);
  }
}

TEST(Greedy, PaperSmallAlwaysSucceedsOver200Episodes) {
  const ScenarioConfig cfg = PresetConfig("paper-small");
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  const auto episodes = RunEpisodes(env, greedy, /*run_seed=*/1, 200);
  int successes = 0;
  for (const auto& m : episodes) successes += m.success ? 1 : 0;
  EXPECT_EQ(successes, 200);
  EXPECT_DOUBLE_EQ(Summarize(episodes)["success_rate"].get<double>(), 1.0);
}

TEST(Greedy, PaperLargeSucceeds) { ExpectGreedyCovers(PresetConfig("paper-large"), 40, 7); }

TEST(Greedy, DenselyObstructedPaperSmallFinishesEveryEpisode) {
  // 10 random obstacles on 5 x 5 with 2 UAVs: before trapped starts were redrawn
  // (world/start_layout.h) 0.7 % of these episodes could not be finished.
  ScenarioConfig cfg = PresetConfig("paper-small");
  cfg.map.obstacles = 10;
  ExpectGreedyCovers(cfg, 1000, 1);
}

TEST(Greedy, PaperLargeWithoutSensingLearnsObstaclesByBumping) {
  // sense_radius = 0: a UAV learns an obstacle only by flying into it (Env writes it into
  // its CDM); before that it kept flying into it, and 18 % of the episodes failed.
  ScenarioConfig cfg = PresetConfig("paper-large");
  cfg.fleet.sense_radius = 0;
  ExpectGreedyCovers(cfg, 40, 7);
}

TEST(Greedy, RandomObstacleMapsAndFleetSizes) {
  // Dense random obstacles make dead ends and corridors where UAVs must give way.
  struct Case {
    int rows, cols, obstacles, uavs, episodes;
  };
  for (const Case c : {Case{6, 8, 6, 1, 100}, Case{5, 5, 6, 3, 400}, Case{6, 8, 12, 4, 400},
                       Case{2, 10, 3, 3, 400}, Case{8, 8, 20, 8, 200}, Case{15, 15, 30, 5, 60}}) {
    SCOPED_TRACE(::testing::Message() << c.rows << "x" << c.cols << ", " << c.obstacles
                                      << " obstacles, " << c.uavs << " UAVs");
    GreedyPolicy greedy;
    const int checked = test::ExpectCoverageOnConnectedMaps(
        greedy, test::RandomScenario(c.rows, c.cols, c.obstacles, c.uavs), c.episodes, 100);
    EXPECT_GE(checked, c.episodes / 10);
  }
}

TEST(Greedy, WiderSensingSucceeds) {
  ScenarioConfig cfg = PresetConfig("paper-large");
  cfg.fleet.sense_radius = 2;
  ExpectGreedyCovers(cfg, 20, 3);
}

TEST(Greedy, SharedMapFloorSmall) {
  for (int uavs : {1, 2, 3})
    ExpectGreedyCovers(MapScenario(SharedMap("floor_small.map"), uavs), 20, 11);
}

TEST(Greedy, SharedMapReal) {
  for (int uavs : {1, 2, 4}) ExpectGreedyCovers(MapScenario(SharedMap("real.map"), uavs), 30, 12);
}

TEST(Greedy, SharedMapTerrainSmall) {
  for (int uavs : {1, 3, 5})
    ExpectGreedyCovers(MapScenario(SharedMap("terrain_small.map"), uavs), 15, 13);
}

TEST(Greedy, SharedMapFloorMedium) {
  for (int uavs : {2, 4})
    ExpectGreedyCovers(MapScenario(SharedMap("floor_medium.map"), uavs), 4, 14);
}

TEST(Greedy, SharedMapAr0205sr) {
  // 220 x 220 cells, 13088 free, most of the map unknown walls: one episode with 8 UAVs.
  ExpectGreedyCovers(MapScenario(SharedMap("AR0205SR.map"), 8), 1, 15);
}

TEST(Greedy, SurvivorCoversAloneWhenAllOthersFail) {
  ScenarioConfig cfg;
  cfg.area.width_m = 1200;  // 6 x 6 cells
  cfg.area.height_m = 1200;
  cfg.map.obstacles = 3;
  cfg.fleet.uavs = 4;
  cfg.fleet.endurance_s = 1e6;
  for (int u = 1; u < 4; ++u) {
    world::FailureSpec f;
    f.uav = u;
    if (u == 3) {
      f.after_cells = 2;  // paper Fig. 16-17: fails after covering some cells
    } else {
      f.at_step = 2 + u;
    }
    cfg.faults.failure.push_back(f);
  }
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  for (int k = 0; k < 30; ++k) {
    const EpisodeMetrics m = RunEpisode(env, greedy, EpisodeSeed(5, k));
    ASSERT_TRUE(m.success) << "episode " << k;
    EXPECT_EQ(m.uavs_failed, 3);
    EXPECT_TRUE(env.alive(0));
    EXPECT_FALSE(env.alive(1));
  }
}

TEST(Greedy, SucceedsUnderCommLossAndLimitedRange) {
  ScenarioConfig cfg = PresetConfig("paper-large");
  cfg.fleet.endurance_s = 1e6;
  cfg.faults.random_comm_loss_rate = 0.05;
  cfg.faults.random_comm_loss_max_steps = 10;
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 0, .end_step = 30});
  ExpectGreedyCovers(cfg, 20, 21);
  cfg.faults = {};
  cfg.comms.ugv_range_m = 1000;  // only near the centre
  cfg.comms.peer_range_m = 400;
  ExpectGreedyCovers(cfg, 20, 22);
}

TEST(Greedy, EarlierTargetsAndGoalsAreRespected) {
  // Two UAVs side by side on an open map hear each other: UAV 1 never moves onto UAV 0's
  // target, never swaps with it and never picks UAV 0's goal; every step without a collision.
  const ScenarioConfig cfg = PresetConfig("paper-large");
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  for (int k = 0; k < 10; ++k) {
    env.Reset(EpisodeSeed(9, k));
    greedy.BeginEpisode(env, PolicySeed(EpisodeSeed(9, k)));
    while (!env.done()) {
      for (int i = 0; i < env.num_uavs(); ++i) {
        const world::Move m = greedy.Act(env, i);
        const world::Pos target = world::Apply(env.pos(i), m);
        for (int j = 0; j < i; ++j) {
          ASSERT_NE(target, env.PendingTarget(j));
          ASSERT_FALSE(target == env.pos(j) && env.PendingTarget(j) == env.pos(i));
          if (greedy.goal(i).Valid()) {
            ASSERT_NE(greedy.goal(i), greedy.goal(j));
          }
        }
        env.Choose(i, m);
      }
      env.Step();
    }
    EXPECT_TRUE(env.success());
    EXPECT_EQ(env.metrics().collisions_obstacle, 0);  // adjacent obstacles are always sensed
  }
}

TEST(Greedy, Deterministic) {
  const ScenarioConfig cfg = PresetConfig("paper-large");
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  const EpisodeMetrics a = RunEpisode(env, greedy, 42);
  const EpisodeMetrics b = RunEpisode(env, greedy, 42);
  EXPECT_EQ(world::ScalarMetrics(a), world::ScalarMetrics(b));
  EXPECT_EQ(a.coverage_curve, b.coverage_curve);
  bool differs = false;
  for (uint64_t s = 43; s < 48 && !differs; ++s) {
    differs = world::ScalarMetrics(RunEpisode(env, greedy, s)) != world::ScalarMetrics(a);
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace sert::planners
