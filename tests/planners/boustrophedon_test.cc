// The boustrophedon reference: strips of near-equal area in snake order, and full coverage
// without faults.
#include "sert/planners/boustrophedon.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "test_util.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using test::MapScenario;
using test::PresetConfig;
using test::SharedMap;
using world::Env;
using world::ScenarioConfig;
using world::World;

using testutil::P;

TEST(Boustrophedon, StripsFollowTheSnakeOrder) {
  const world::GridMap map = world::ParseMap("....\n....\n....\n", "open");
  const std::vector<Pos> starts = {P(0, 0)};
  const auto strips = SnakeStrips(map, starts, 2);
  ASSERT_EQ(strips.size(), 2u);
  // 12 cells: row 0 left to right, row 1 right to left, row 2 left to right; 6 and 6.
  EXPECT_EQ(strips[0], (std::vector<Pos>{P(0, 0), P(0, 1), P(0, 2), P(0, 3), P(1, 3), P(1, 2)}));
  EXPECT_EQ(strips[1], (std::vector<Pos>{P(1, 1), P(1, 0), P(2, 0), P(2, 1), P(2, 2), P(2, 3)}));
}

TEST(Boustrophedon, StripsSweepAlongTheLongerSideAndSkipUnreachable) {
  // Taller than wide: the snake runs down column 0, up column 1, down column 2. (2,1) and
  // the bottom row are cut off from the start.
  const world::GridMap map = world::ParseMap("...\n.#.\n#.#\n...\n", "tall");
  const std::vector<Pos> starts = {P(0, 0)};
  const auto strips = SnakeStrips(map, starts, 3);
  std::vector<Pos> all;
  for (const auto& s : strips) all.insert(all.end(), s.begin(), s.end());
  EXPECT_EQ(all, (std::vector<Pos>{P(0, 0), P(1, 0), P(0, 1), P(0, 2), P(1, 2)}));
  for (const auto& s : strips) EXPECT_GE(s.size(), 1u);
  for (const auto& s : strips) EXPECT_LE(s.size(), 2u);
}

TEST(Boustrophedon, RoutesPartitionTheReachableCells) {
  const ScenarioConfig cfg = PresetConfig("paper-large");
  Env env(World::Make(cfg));
  env.Reset(77);
  BoustrophedonPolicy policy;
  policy.BeginEpisode(env, 1);
  std::set<int> seen;
  size_t total = 0;
  for (int i = 0; i < env.num_uavs(); ++i) {
    const auto& route = policy.route(i);
    EXPECT_GE(route.size(), 43u);  // 220 reachable cells or fewer over 5: 44 each, +-1
    EXPECT_LE(route.size(), 44u);
    for (const Pos p : route) seen.insert(env.truth().Index(p));
    total += route.size();
  }
  EXPECT_EQ(total, seen.size());
  EXPECT_EQ(static_cast<int>(seen.size()), env.metrics().cells_to_cover);
}

void ExpectBoustrophedonCovers(const ScenarioConfig& cfg, int episodes, uint64_t run_seed) {
  Env env(World::Make(cfg));
  BoustrophedonPolicy policy;
  for (int k = 0; k < episodes; ++k) {
    const EpisodeMetrics m = RunEpisode(env, policy, EpisodeSeed(run_seed, k));
    ASSERT_TRUE(m.success) << "episode " << k << ": covered " << m.covered_cells << " of "
                           << m.cells_to_cover << " in " << m.steps << " steps";
    EXPECT_GE(m.lb_gap, 0.0);
  }
}

TEST(Boustrophedon, CoversPaperPresets) {
  ExpectBoustrophedonCovers(PresetConfig("paper-small"), 100, 1);
  ExpectBoustrophedonCovers(PresetConfig("paper-large"), 30, 2);
}

TEST(Boustrophedon, CoversSharedMaps) {
  ExpectBoustrophedonCovers(MapScenario(SharedMap("floor_small.map"), 2), 10, 3);
  ExpectBoustrophedonCovers(MapScenario(SharedMap("real.map"), 3), 20, 4);
  ExpectBoustrophedonCovers(MapScenario(SharedMap("terrain_small.map"), 4), 10, 5);
  ExpectBoustrophedonCovers(MapScenario(SharedMap("floor_medium.map"), 3), 3, 6);
}

TEST(Boustrophedon, CoversRandomObstacleMaps) {
  struct Case {
    int rows, cols, obstacles, uavs, episodes;
  };
  for (const Case c : {Case{5, 5, 6, 3, 400}, Case{6, 8, 12, 4, 400}, Case{2, 10, 3, 3, 400},
                       Case{8, 8, 20, 8, 200}, Case{15, 15, 30, 5, 60}}) {
    SCOPED_TRACE(::testing::Message() << c.rows << "x" << c.cols << ", " << c.obstacles
                                      << " obstacles, " << c.uavs << " UAVs");
    BoustrophedonPolicy policy;
    const int checked = test::ExpectCoverageOnConnectedMaps(
        policy, test::RandomScenario(c.rows, c.cols, c.obstacles, c.uavs), c.episodes, 200);
    EXPECT_GE(checked, c.episodes / 10);
  }
}

TEST(Boustrophedon, SingleUavSweepIsExactOnAnOpenRow) {
  // One UAV at the left end of a 1x6 corridor sweeps it in 5 steps: the bound exactly.
  const std::string map = test::WriteTempFile("row.txt", "U.....\n");
  ScenarioConfig cfg = MapScenario(map, 1);
  Env env(World::Make(cfg));
  BoustrophedonPolicy policy;
  const EpisodeMetrics m = RunEpisode(env, policy, 1);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.steps, 5);
  EXPECT_EQ(m.lb_steps, 5);
  EXPECT_EQ(m.overlap_cells, 0);
}

}  // namespace
}  // namespace sert::planners
