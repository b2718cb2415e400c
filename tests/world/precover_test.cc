// Env::PreCover, the world side of training's mid-mission starts (DESIGN.md §4 "Mid-mission
// starts"): cells covered as an earlier part of the mission left them, known to every flying
// UAV's CDM and the UGV but not to the UAVs' own maps; entering one is overlap.
#include <gtest/gtest.h>

#include <vector>

#include "sert/core/error.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

// 3 x 4 grid with an obstacle at [1,3]; UAV 0 at [0,0], UAV 1 at [2,0]; sense radius 1.
//   . . . .
//   . . . #
//   . . . .
Env TwoUavs() { return MakeEnv(AsciiScenario("....\n...#\n....\n", {{0, 0}, {2, 0}})); }

TEST(PreCover, MarksTheCellsCoveredForTheFleetButNotInTheUavsOwnMaps) {
  Env env = TwoUavs();
  const int a = env.truth().Index(P(0, 2));
  const int b = env.truth().Index(P(1, 2));
  const int obstacle = env.truth().Index(P(1, 3));
  ASSERT_EQ(env.covered_count(), 2);
  const std::vector<int> cells = {a, b};
  env.PreCover(cells);
  EXPECT_EQ(env.covered_count(), 4);
  EXPECT_TRUE(env.Covered(P(0, 2)));
  EXPECT_TRUE(env.Covered(P(1, 2)));
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(env.cdm(i)[a], kCov) << i;
    EXPECT_EQ(env.cdm(i)[b], kCov) << i;
    EXPECT_EQ(env.cdm(i)[obstacle], kObs) << i;  // sensed from [0,2] and [1,2]
    EXPECT_EQ(env.self_cdm(i)[a], kFree) << i;
    EXPECT_EQ(env.self_cdm(i)[obstacle], kFree) << i;
  }
  EXPECT_EQ(env.ugv_cdm()[a], kCov);
  EXPECT_EQ(env.ugv_cdm()[obstacle], kObs);
  // The coverage curve starts at what is covered now: 4 of 11 cells.
  ASSERT_EQ(env.metrics().coverage_curve.size(), 1u);
  EXPECT_FLOAT_EQ(env.metrics().coverage_curve[0], 4.0f / 11.0f);

  // UAV 0 flies [0,1] (new), then [0,2] (pre-covered: overlap, no new cell).
  StepJoint(env, {kR, kR});
  StepJoint(env, {kR, kR});
  EXPECT_EQ(env.metrics().overlap_per_uav[0], 1);
  EXPECT_EQ(env.metrics().new_cells_per_uav[0], 1);
  EXPECT_EQ(env.covered_count(), 7);  // [0,1], [2,1], [2,2] new; [0,2] was covered
}

TEST(PreCover, CoveringEverythingLeftEndsTheEpisodeAsASuccess) {
  Env env = MakeEnv(AsciiScenario("...\n", {{0, 0}}));
  const std::vector<int> cells = {1, 2};
  env.PreCover(cells);
  EXPECT_TRUE(env.done());
  EXPECT_TRUE(env.success());
}

TEST(PreCover, RefusesCellsThatNeedNoCoverAndAnyCallAfterTheFirstMove) {
  {
    Env env = TwoUavs();
    const std::vector<int> obstacle = {env.truth().Index(P(1, 3))};
    EXPECT_THROW(env.PreCover(obstacle), InputError);
    const std::vector<int> off = {12};
    EXPECT_THROW(env.PreCover(off), InputError);
  }
  {
    Env env = TwoUavs();
    env.Choose(0, kR);
    const std::vector<int> cells = {env.truth().Index(P(0, 2))};
    EXPECT_THROW(env.PreCover(cells), InputError);
  }
  {
    Env env = TwoUavs();
    StepJoint(env, {kR, kR});
    const std::vector<int> cells = {env.truth().Index(P(0, 3))};
    EXPECT_THROW(env.PreCover(cells), InputError);
  }
}

}  // namespace
}  // namespace sert::world
