// The summary kind of the global state (world/observation.h EncodeGlobal, StateKind::kSummary):
// its layout on hand-built views, a size that does not depend on the grid, and equal encodings
// of a grid and the same grid scaled up, which is what lets one mixer fly both.
#include <gtest/gtest.h>

#include <vector>

#include "sert/world/observation.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

constexpr float kPastTheEnd = -7.0f;

std::vector<float> SummaryOf(const GlobalView& g, int blocks) {
  const StateSpec spec{StateKind::kSummary, blocks};
  const int size = GlobalObsSize(g.rows, g.cols, g.uavs, spec);
  std::vector<float> out(static_cast<size_t>(size) + 1, kPastTheEnd);
  EncodeGlobal(g, out.data(), spec);
  EXPECT_EQ(out.back(), kPastTheEnd) << "wrote past the end";
  out.pop_back();
  return out;
}

GlobalView SummaryView(int rows, int cols, const std::vector<uint8_t>& cdm,
                       const std::vector<Pos>& at) {
  GlobalView g;
  g.rows = rows;
  g.cols = cols;
  g.uavs = static_cast<int>(at.size());
  g.cdm = cdm.data();
  g.positions = at.data();
  g.endurance_left = 0.25f;
  return g;
}

TEST(GlobalSummary, SizeDependsOnTheBlocksAndTheFleetOnly) {
  const StateSpec spec{StateKind::kSummary, 8};
  EXPECT_EQ(GlobalObsSize(5, 5, 2, spec), 3 * 64 + 6 + 2);
  EXPECT_EQ(GlobalObsSize(220, 220, 2, spec), 3 * 64 + 6 + 2);
  EXPECT_EQ(GlobalObsSize(15, 40, 5, spec), 3 * 64 + 15 + 2);
  EXPECT_EQ(GlobalObsSize(15, 15, 5, StateSpec{StateKind::kSummary, 3}), 27 + 15 + 2);
  EXPECT_EQ(GlobalObsSize(15, 15, 5, StateSpec{}), 1576);  // the grid kind as before
}

TEST(GlobalSummary, LayoutOnAHandBuiltView) {
  // 2 x 4 cells in 2 x 2 blocks of 1 x 2 cells:
  //   row 0: c . | # .      blocks (0,0) left 1/2, obstacle 0;   (0,1) left 1/2, obstacle 1/2
  //   row 1: # # | c c      blocks (1,0) left 0,   obstacle 1;   (1,1) left 0,   obstacle 0
  const std::vector<uint8_t> cdm = {kCov, kFree, kObs, kFree, kObs, kObs, kCov, kCov};
  const std::vector<Pos> at = {P(0, 3), kNoPos, P(1, 2)};
  const auto s = SummaryOf(SummaryView(2, 4, cdm, at), 2);
  ASSERT_EQ(s.size(), 3u * 4 + 3 * 3 + 2);
  EXPECT_EQ(std::vector<float>(s.begin(), s.begin() + 4),
            std::vector<float>({0.5f, 0.5f, 0.0f, 0.0f}));  // share left
  EXPECT_EQ(std::vector<float>(s.begin() + 4, s.begin() + 8),
            std::vector<float>({0.0f, 0.5f, 1.0f, 0.0f}));  // share known obstacle
  EXPECT_EQ(std::vector<float>(s.begin() + 8, s.begin() + 12),
            std::vector<float>({0.0f, 1.0f, 0.0f, 1.0f}));  // UAVs per block
  // Per slot: alive, (row + 0.5) / rows, (col + 0.5) / cols; a failed slot is zeros.
  EXPECT_EQ(std::vector<float>(s.begin() + 12, s.begin() + 21),
            std::vector<float>({1.0f, 0.25f, 0.875f, 0.0f, 0.0f, 0.0f, 1.0f, 0.75f, 0.625f}));
  EXPECT_EQ(s[21], 0.25f);        // endurance left
  EXPECT_EQ(s[22], 2.0f / 8.0f);  // share of the grid's cells left
}

TEST(GlobalSummary, AGridWithFewerRowsThanBlocksLeavesEmptyBlocksAtZero) {
  // 1 x 3 cells in 4 x 4 blocks: the one row is in block row 0; columns 0, 1, 2 in block
  // columns 0, 1, 2; block column 3 and block rows 1–3 hold no cell.
  const std::vector<uint8_t> cdm = {kFree, kObs, kCov};
  const std::vector<Pos> at = {P(0, 0)};
  const auto s = SummaryOf(SummaryView(1, 3, cdm, at), 4);
  std::vector<float> left(16, 0.0f), obstacle(16, 0.0f), uavs(16, 0.0f);
  left[0] = 1.0f;
  obstacle[1] = 1.0f;
  uavs[0] = 1.0f;
  EXPECT_EQ(std::vector<float>(s.begin(), s.begin() + 16), left);
  EXPECT_EQ(std::vector<float>(s.begin() + 16, s.begin() + 32), obstacle);
  EXPECT_EQ(std::vector<float>(s.begin() + 32, s.begin() + 48), uavs);
  EXPECT_EQ(std::vector<float>(s.begin() + 48, s.end()),
            std::vector<float>({1.0f, 0.5f, 1.0f / 6.0f, 0.25f, 1.0f / 3.0f}));
}

TEST(GlobalSummary, AGridScaledUpEncodesAsTheGridItself) {
  // A 4 x 4 map and the same map with every cell a 3 x 3 square of 12 x 12, the UAVs at the
  // squares' centres (row r -> 3r + 1): the summaries of 4 x 4 blocks are equal, so a mixer
  // trained on one weighs the UAVs of the other alike.
  const std::vector<uint8_t> small = {kCov,  kFree, kObs,  kFree,  //
                                      kFree, kCov,  kCov,  kFree,  //
                                      kObs,  kObs,  kFree, kCov,   //
                                      kFree, kFree, kFree, kFree};
  std::vector<uint8_t> large(144);
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c)
      large[static_cast<size_t>(r * 12 + c)] = small[(r / 3) * 4 + c / 3];
  }
  const std::vector<Pos> at_small = {P(0, 1), P(3, 2), kNoPos};
  const std::vector<Pos> at_large = {P(1, 4), P(10, 7), kNoPos};
  EXPECT_EQ(SummaryOf(SummaryView(4, 4, small, at_small), 4),
            SummaryOf(SummaryView(12, 12, large, at_large), 4));
  // ... and the grid kind's sizes differ, so its mixer could not.
  EXPECT_NE(GlobalObsSize(4, 4, 3), GlobalObsSize(12, 12, 3));
}

}  // namespace
}  // namespace sert::world
