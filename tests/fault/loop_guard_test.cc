// The loop guard of greedy execution (fault/loop_guard.h; DESIGN.md §5 "Loop guard"): on
// hand-built views, the greedy move is kept while its target is unvisited, a revisit takes the
// least-visited move (ties by value, then move index), a failed move counts as a visit, and a
// CDM change restarts the count; on whole episodes of fixed-weight networks, the guard
// finishes missions that plain greedy execution loops in, and leaves an episode where it
// changes nothing exactly as it was.
#include "sert/fault/loop_guard.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <vector>

#include "fault_test_util.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/planners/rollout.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT
using world::Move;
using world::Pos;

constexpr uint8_t kGuardAll = 0b1111;
constexpr uint8_t kGuardCovered = static_cast<uint8_t>(world::Cell::kCovered);

uint8_t GuardBit(Move m) { return static_cast<uint8_t>(1u << static_cast<int>(m)); }

// A rows x cols view at `self` over `cdm`.
world::LocalView GuardView(const std::vector<uint8_t>& cdm, int rows, int cols, Pos self) {
  world::LocalView v;
  v.rows = rows;
  v.cols = cols;
  v.cdm = cdm.data();
  v.self = self;
  return v;
}

// Values that prefer `m`, then the moves in index order.
QRow GuardPrefer(Move m) {
  QRow q = {0.4f, 0.3f, 0.2f, 0.1f};
  q[static_cast<size_t>(m)] = 1.0f;
  return q;
}

// One UAV's guard on a 3 x 3 grid, every cell covered but `uncovered` (row-major indices).
struct Guard3x3 {
  explicit Guard3x3(std::initializer_list<int> uncovered) : cdm(9, kGuardCovered) {
    for (int c : uncovered) cdm[static_cast<size_t>(c)] = 0;
    g.Reset(1, 3, 3);
  }
  Move Choose(Pos self, const QRow& values, uint8_t legal = kGuardAll) {
    return g.Choose(0, GuardView(cdm, 3, 3, self), values, legal);
  }
  LoopGuard g;
  std::vector<uint8_t> cdm;
};

// Every move but `m`.
uint8_t AllBut(Move m) { return kGuardAll & static_cast<uint8_t>(~GuardBit(m)); }

TEST(LoopGuard, KeepsTheGreedyMoveWhileItsTargetIsUnvisited) {
  Guard3x3 t({8});
  // A walk along new cells: right, right, down from (0, 0).
  EXPECT_EQ(t.Choose(P(0, 0), GuardPrefer(Move::kRight)), Move::kRight);
  EXPECT_EQ(t.Choose(P(0, 1), GuardPrefer(Move::kRight)), Move::kRight);
  EXPECT_EQ(t.Choose(P(0, 2), GuardPrefer(Move::kDown)), Move::kDown);
  EXPECT_EQ(t.g.overrides(), 0);
}

TEST(LoopGuard, ARevisitTakesTheLeastVisitedMoveTiesByValue) {
  Guard3x3 t({8});
  // (1, 1) -> right to (1, 2) -> greedy left back to (1, 1): visited, so the guard picks among
  // up, down and right of (1, 1)... first it must see (1, 1) once.
  EXPECT_EQ(t.Choose(P(1, 1), GuardPrefer(Move::kRight)), Move::kRight);
  // At (1, 2) greedy says left, into the visited (1, 1); up (0, 2) and down (2, 2) are
  // unvisited; right is off the grid (not legal). Values: up 0.4 > down 0.3.
  const uint8_t legal = AllBut(Move::kRight);
  EXPECT_EQ(t.Choose(P(1, 2), GuardPrefer(Move::kLeft), legal), Move::kUp);
  EXPECT_EQ(t.g.overrides(), 1);
  // With down valued above up, down wins the tie of zero visits.
  Guard3x3 h({8});
  h.Choose(P(1, 1), GuardPrefer(Move::kRight));
  QRow q = GuardPrefer(Move::kLeft);
  q[static_cast<size_t>(Move::kDown)] = 0.9f;
  EXPECT_EQ(h.Choose(P(1, 2), q, legal), Move::kDown);
}

TEST(LoopGuard, AMoveThatFailedCountsAsAVisitOfItsTarget) {
  Guard3x3 t({0});
  // Greedy right from (1, 1) twice; the UAV did not move (blocked), so the second time
  // (1, 2) counts as visited and the least-visited other move is taken.
  EXPECT_EQ(t.Choose(P(1, 1), GuardPrefer(Move::kRight)), Move::kRight);
  const Move second = t.Choose(P(1, 1), GuardPrefer(Move::kRight));
  EXPECT_NE(second, Move::kRight);
  EXPECT_EQ(second, Move::kUp);  // up, down, left unvisited; up has the highest value
  EXPECT_EQ(t.g.overrides(), 1);
}

TEST(LoopGuard, ACdmChangeRestartsTheCount) {
  Guard3x3 t({0, 8});
  t.Choose(P(1, 1), GuardPrefer(Move::kRight));
  // Another UAV covered (2, 2): the CDM changed, so the way back to (1, 1) is greedy again.
  t.cdm[8] = kGuardCovered;
  EXPECT_EQ(t.Choose(P(1, 2), GuardPrefer(Move::kLeft), AllBut(Move::kRight)), Move::kLeft);
  EXPECT_EQ(t.g.overrides(), 0);
}

TEST(LoopGuard, BreaksATwoCellOscillationAndReachesTheLastCell) {
  // A 1 x 5 corridor covered but for its far end; values that send the UAV left at column 1
  // and right at column 0 make plain greedy oscillate for ever. The guard gets it out.
  const int cols = 5;
  std::vector<uint8_t> cdm(cols, kGuardCovered);
  cdm[4] = 0;
  auto values = [](Pos p) {
    return p.col == 0 ? GuardPrefer(Move::kRight) : GuardPrefer(Move::kLeft);
  };
  auto legal = [&](Pos p) {
    uint8_t m = GuardBit(Move::kLeft) | GuardBit(Move::kRight);
    if (p.col == 0) m &= static_cast<uint8_t>(~GuardBit(Move::kLeft));
    if (p.col == cols - 1) m &= static_cast<uint8_t>(~GuardBit(Move::kRight));
    return m;
  };
  auto run = [&](bool guarded) {
    LoopGuard g;
    g.Reset(1, 1, cols);
    Pos p = P(0, 1);
    for (int step = 0; step < 100; ++step) {
      const auto v = GuardView(cdm, 1, cols, p);
      const Move m =
          guarded ? g.Choose(0, v, values(p), legal(p)) : GreedyMove(values(p), legal(p));
      p = world::Apply(p, m);
      if (p.col == cols - 1) return step + 1;
    }
    return -1;
  };
  EXPECT_EQ(run(false), -1);
  const int steps = run(true);
  EXPECT_GT(steps, 0);
  EXPECT_LE(steps, 8);  // 1 -> 0 -> 1 (revisit: right) -> 2 -> 3 -> 4
}

TEST(LoopGuard, FinishesMissionsPlainGreedyLoopsInAndChangesNothingElse) {
  // Random fixed-weight networks loop in many episodes of an open 4 x 4 grid.
  const auto w = world::World::Make(OpenScenario(4, 4, {{0, 0}, {3, 3}}));
  world::Env env(w);
  int plain_done = 0;
  int guarded_done = 0;
  const int episodes = 12;
  for (uint64_t net = 1; net <= 3; ++net) {
    auto learner = FixedLearner(*w, net);
    FaultTolerantPolicy plain(learner, {}, ExecutionMode::kStale, "sert-dqn");
    FaultTolerantPolicy guarded(learner, {}, ExecutionMode::kStale, "sert-dqn-guard", true);
    for (int k = 0; k < episodes; ++k) {
      const uint64_t seed = planners::EpisodeSeed(5, k);
      const FaultEpisode a = RunFaultEpisode(env, plain, nullptr, seed);
      const FaultEpisode b = RunFaultEpisode(env, guarded, nullptr, seed);
      plain_done += a.metrics.success ? 1 : 0;
      guarded_done += b.metrics.success ? 1 : 0;
      EXPECT_EQ(a.faults.loop_guard_overrides, 0);
      if (b.faults.loop_guard_overrides == 0) {
        EXPECT_EQ(a.metrics.steps, b.metrics.steps);
        EXPECT_EQ(a.metrics.coverage_curve, b.metrics.coverage_curve);
      }
    }
  }
  EXPECT_EQ(guarded_done, 3 * episodes);
  EXPECT_LT(plain_done, 3 * episodes);  // else the test shows nothing
}

}  // namespace
}  // namespace sert::fault
