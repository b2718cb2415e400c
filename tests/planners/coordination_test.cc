// The shared move rules: conflicts with earlier UAVs, dead ends and the forced exit of a
// later UAV, on hand-made maps.
#include "sert/planners/coordination.h"

#include <gtest/gtest.h>

#include "sert/planners/greedy.h"
#include "sert/planners/rollout.h"
#include "test_util.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using world::Env;
using world::Move;
using world::World;

using testutil::P;

TEST(Coordination, DeadEndExit) {
  const world::GridMap map = world::ParseMap("...\n#.#\n", "m");
  std::vector<uint8_t> cells(6, 0);
  for (int k = 0; k < 6; ++k) {
    if (map.BlockedAt(k))
      cells[static_cast<size_t>(k)] = static_cast<uint8_t>(world::Cell::kObstacle);
  }
  EXPECT_EQ(DeadEndExit(map, cells.data(), P(1, 1)), P(0, 1));  // walls left and right
  EXPECT_EQ(DeadEndExit(map, cells.data(), P(0, 0)), P(0, 1));  // corner above a wall
  EXPECT_FALSE(DeadEndExit(map, cells.data(), P(0, 1)).Valid());
}

TEST(Coordination, EarlierTargetsAndSwapsAreConflicts) {
  // UAV 0 at (0,0), UAV 1 at (0,1) on a 2x3 open map.
  Env env(test::TextMapWorld("map.txt", "UU.\n...\n"));
  env.Reset(1);
  env.Choose(0, Move::kDown);  // UAV 0 -> (1,0)
  EXPECT_TRUE(ConflictsWithEarlier(env, 1, P(1, 0)));
  EXPECT_FALSE(ConflictsWithEarlier(env, 1, P(0, 0)));  // (0,0) is being vacated
  EXPECT_FALSE(SafeMove(env, 1, P(1, 0), env.cdm(1)));
  EXPECT_TRUE(SafeMove(env, 1, P(0, 2), env.cdm(1)));
  EXPECT_FALSE(SafeMove(env, 1, P(-1, 1), env.cdm(1)));  // off the grid

  Env swap(test::TextMapWorld("map.txt", "UU.\n...\n"));
  swap.Reset(1);
  swap.Choose(0, Move::kRight);                         // UAV 0 -> (0,1), UAV 1's cell
  EXPECT_TRUE(ConflictsWithEarlier(swap, 1, P(0, 0)));  // swap
  EXPECT_FALSE(ConflictsWithEarlier(swap, 1, P(0, 2)));
}

TEST(Coordination, LaterUavForcedOutOfADeadEnd) {
  // UAV 1 sits in a dead end whose only exit is (0,2); UAV 0 beside it keeps clear of it.
  Env env(test::TextMapWorld("map.txt", ".U..\n.#U#\n"));
  env.Reset(1);
  EXPECT_FALSE(SafeMove(env, 0, P(0, 2), env.cdm(0)));
  EXPECT_TRUE(SafeMove(env, 0, P(0, 0), env.cdm(0)));
  GreedyPolicy greedy;
  greedy.BeginEpisode(env, 1);
  EXPECT_EQ(greedy.Act(env, 0), Move::kLeft);
  // And the whole episode runs without a collision.
  const EpisodeMetrics m = RunEpisode(env, greedy, 1);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.collisions_uav, 0);
}

TEST(Coordination, FallbackDrawsAmongSafeMoves) {
  Env env(test::TextMapWorld("map.txt", "UU.\n...\n"));
  env.Reset(1);
  env.Choose(0, Move::kRight);  // into UAV 1's cell: UAV 1 moving left would swap
  Rng rng(3);
  int right = 0;
  int down = 0;
  for (int k = 0; k < 60; ++k) {
    const Move m = FallbackMove(env, 1, env.cdm(1), rng);
    ASSERT_NE(m, Move::kLeft);
    ASSERT_NE(m, Move::kUp);  // off the grid
    right += m == Move::kRight ? 1 : 0;
    down += m == Move::kDown ? 1 : 0;
  }
  EXPECT_GT(right, 0);
  EXPECT_GT(down, 0);
}

}  // namespace
}  // namespace sert::planners
