// The coverage lower bound on hand-made maps (values computed by hand in the comments).
#include "sert/planners/lower_bound.h"

#include <gtest/gtest.h>

#include <vector>

#include "sert/core/error.h"
#include "sert/world/grid_map.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using world::GridMap;
using world::ParseMap;
using world::Pos;

using testutil::P;

TEST(LowerBound, AreaTermBindsOnOpenGrid) {
  // 3x3 open, one UAV in the centre: F = 9, ceil(8 / 1) = 8; farthest corner 2 steps away.
  const GridMap map = ParseMap("...\n...\n...\n", "open3");
  const std::vector<Pos> starts = {P(1, 1)};
  const CoverageBound b = CoverageLowerBound(map, starts);
  EXPECT_EQ(b.free_reachable, 9);
  EXPECT_EQ(b.distinct_starts, 1);
  EXPECT_EQ(b.fleet, 1);
  EXPECT_EQ(b.area_term, 8);
  EXPECT_EQ(b.distance_term, 2);
  EXPECT_EQ(b.steps, 8);
}

TEST(LowerBound, DistanceTermBindsInCorridor) {
  // 1x9 corridor, UAVs at columns 0 and 1: ceil((9 - 2) / 2) = 4, but column 8 is 7 steps
  // from the nearer start.
  const GridMap map = ParseMap(".........\n", "corridor");
  const std::vector<Pos> starts = {P(0, 0), P(0, 1)};
  const CoverageBound b = CoverageLowerBound(map, starts);
  EXPECT_EQ(b.area_term, 4);
  EXPECT_EQ(b.distance_term, 7);
  EXPECT_EQ(b.steps, 7);
}

TEST(LowerBound, DistanceFollowsDetoursAroundObstacles) {
  // ...      Starts (2,0) and (2,1). F = 7, ceil(5 / 2) = 3. Cell (0,0) is 2 rows up but the
  // ##.      wall forces the way (2,1)->(2,2)->(1,2)->(0,2)->(0,1)->(0,0): 5 steps.
  // ...
  const GridMap map = ParseMap("...\n##.\n...\n", "detour");
  const std::vector<Pos> starts = {P(2, 0), P(2, 1)};
  const CoverageBound b = CoverageLowerBound(map, starts);
  EXPECT_EQ(b.free_reachable, 7);
  EXPECT_EQ(b.area_term, 3);
  EXPECT_EQ(b.distance_term, 5);
  EXPECT_EQ(b.steps, 5);
}

TEST(LowerBound, WalledInCellsAreExcluded) {
  // The centre cell is free but walled in: F = 25 - 8 walls - 1 = 16, ceil(15 / 1) = 15;
  // the far corner (4,4) is 8 steps from (0,0).
  const GridMap map = ParseMap(".....\n.###.\n.#.#.\n.###.\n.....\n", "ring");
  const std::vector<Pos> starts = {P(0, 0)};
  const CoverageBound b = CoverageLowerBound(map, starts);
  EXPECT_EQ(map.CountFree(), 17);
  EXPECT_EQ(b.free_reachable, 16);
  EXPECT_EQ(b.area_term, 15);
  EXPECT_EQ(b.distance_term, 8);
  EXPECT_EQ(b.steps, 15);
}

TEST(LowerBound, SharedStartsCountOnce) {
  // 2x3 open, both UAVs on (0,0): |S_distinct| = 1, ceil((6 - 1) / 2) = 3; (1,2) is 3 away.
  const GridMap map = ParseMap("...\n...\n", "shared");
  const std::vector<Pos> starts = {P(0, 0), P(0, 0)};
  const CoverageBound b = CoverageLowerBound(map, starts);
  EXPECT_EQ(b.distinct_starts, 1);
  EXPECT_EQ(b.fleet, 2);
  EXPECT_EQ(b.area_term, 3);
  EXPECT_EQ(b.distance_term, 3);
  EXPECT_EQ(b.steps, 3);
}

TEST(LowerBound, ZeroWhenStartsCoverEverything) {
  const GridMap map = ParseMap("..\n", "two");
  const std::vector<Pos> starts = {P(0, 0), P(0, 1)};
  EXPECT_EQ(CoverageLowerBound(map, starts).steps, 0);
}

TEST(LowerBound, StartOnObstacleIsAnInputError) {
  const GridMap map = ParseMap(".#\n", "bad");
  const std::vector<Pos> starts = {P(0, 1)};
  EXPECT_THROW(CoverageLowerBound(map, starts), InputError);
}

TEST(LowerBound, Gap) {
  EXPECT_DOUBLE_EQ(LowerBoundGap(120, 100), 0.2);
  EXPECT_DOUBLE_EQ(LowerBoundGap(100, 100), 0.0);
  EXPECT_DOUBLE_EQ(LowerBoundGap(50, 0), 0.0);
}

}  // namespace
}  // namespace sert::planners
