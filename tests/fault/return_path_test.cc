// The way home of a UAV lost longer than max_loss_s: shortest paths over the cells its CDM
// does not mark as obstacles, checked against hand-counted lengths.
#include "sert/fault/return_path.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "fault_test_util.h"

namespace sert::fault {
namespace {

using testing::P;
using world::Pos;

constexpr uint8_t kObs = static_cast<uint8_t>(world::Cell::kObstacle);

// '#' known obstacle, anything else free or covered.
std::vector<uint8_t> Cdm(const std::vector<std::string>& rows) {
  std::vector<uint8_t> out;
  for (const auto& r : rows) {
    for (char c : r) out.push_back(c == '#' ? kObs : (c == 'c' ? 1 : 0));
  }
  return out;
}

// Follows NextMove to the goal; returns the steps taken (-1 if it ever enters an obstacle or
// does not arrive within `limit`).
int Follow(ReturnPlanner& planner, const std::vector<uint8_t>& cdm, int cols, Pos from, Pos ugv,
           const std::function<bool(Pos)>& arrived, int limit = 100) {
  int steps = 0;
  while (!arrived(from)) {
    const auto m = planner.NextMove(cdm.data(), from, ugv);
    if (!m || steps > limit) return -1;
    from = world::Apply(from, *m);
    if (cdm[static_cast<size_t>(from.row * cols + from.col)] == kObs) return -1;
    ++steps;
  }
  return steps;
}

TEST(ReturnPath, OpenGridIsTheManhattanDistance) {
  const auto cdm = Cdm({".....", ".c...", ".....", "....."});
  ReturnPlanner planner(4, 5);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 5; ++c) {
      const int manhattan = std::abs(r - 2) + std::abs(c - 3);
      EXPECT_EQ(planner.Distance(cdm.data(), P(r, c), P(2, 3)), manhattan);
      EXPECT_EQ(Follow(planner, cdm, 5, P(r, c), P(2, 3), [](Pos p) { return p == P(2, 3); }),
                manhattan);
    }
  }
}

TEST(ReturnPath, RoutesAroundKnownObstacles) {
  // A wall in column 2, open only in the bottom row: from [0,0] to [0,4] is 4 down, 4 right,
  // 4 up = 12 steps.
  const auto cdm = Cdm({"..#..", "..#..", "..#..", "..#..", "....."});
  ReturnPlanner planner(5, 5);
  EXPECT_EQ(planner.Distance(cdm.data(), P(0, 0), P(0, 4)), 12);
  EXPECT_EQ(Follow(planner, cdm, 5, P(0, 0), P(0, 4), [](Pos p) { return p == P(0, 4); }), 12);
}

TEST(ReturnPath, UnknownObstaclesCountAsFree) {
  const auto cdm = Cdm({"....."});
  ReturnPlanner planner(1, 5);
  EXPECT_EQ(planner.Distance(cdm.data(), P(0, 0), P(0, 4)), 4);
}

TEST(ReturnPath, DocksBesideAUgvOnAnObstacle) {
  const auto cdm = Cdm({"...", ".#.", "..."});
  ReturnPlanner planner(3, 3);
  EXPECT_EQ(planner.Distance(cdm.data(), P(0, 0), P(1, 1)), 1);
  EXPECT_EQ(planner.Distance(cdm.data(), P(0, 1), P(1, 1)), 0);
  EXPECT_FALSE(planner.NextMove(cdm.data(), P(0, 1), P(1, 1)).has_value());
}

TEST(ReturnPath, NoKnownWay) {
  const auto cdm = Cdm({".#.", "##.", "..."});
  ReturnPlanner planner(3, 3);
  EXPECT_EQ(planner.Distance(cdm.data(), P(0, 0), P(2, 2)), -1);
  EXPECT_FALSE(planner.NextMove(cdm.data(), P(0, 0), P(2, 2)).has_value());
}

}  // namespace
}  // namespace sert::fault
