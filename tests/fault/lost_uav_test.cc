// The value arithmetic of SERT-DQN+ (paper §4.5.1) on hand-built values: the intermediate
// values a connected UAV receives and the lost-UAV action formula.
#include "sert/fault/lost_uav.h"

#include <gtest/gtest.h>

#include <vector>

namespace sert::fault {
namespace {

using world::Move;

constexpr uint8_t kAll = 0b1111;

TEST(GreedyMove, BestLegalMoveAndLowestIndexOnTies) {
  EXPECT_EQ(GreedyMove({0.1f, 0.9f, 0.3f, 0.9f}, kAll), Move::kDown);
  EXPECT_EQ(GreedyMove({0.1f, 0.9f, 0.3f, 0.2f}, 0b1101), Move::kLeft);  // down masked
}

TEST(IntermediateValues, OthersTakeTheirGreedyMoves) {
  // UAV 0's q_int(a) = w_0 Q_0(a) + w_1 max_legal Q_1 + w_2 max_legal Q_2.
  const std::vector<QRow> q = {{1, 2, 3, 4}, {5, -1, 0, 7}, {0.5f, 0.25f, 2, 1}};
  const std::vector<float> w = {0.5f, 2.0f, 4.0f};
  const std::vector<uint8_t> legal = {kAll, 0b0111, kAll};  // UAV 1 cannot go right
  const std::vector<uint8_t> active = {1, 1, 1};
  const QRow got = IntermediateValues(q, w, legal, active, 0);
  const float others = 2.0f * 5 + 4.0f * 2;
  EXPECT_FLOAT_EQ(got[0], 0.5f * 1 + others);
  EXPECT_FLOAT_EQ(got[1], 0.5f * 2 + others);
  EXPECT_FLOAT_EQ(got[2], 0.5f * 3 + others);
  EXPECT_FLOAT_EQ(got[3], 0.5f * 4 + others);
}

TEST(IntermediateValues, InactiveSlotsAddNothing) {
  const std::vector<QRow> q = {{1, 2, 3, 4}, {100, 100, 100, 100}};
  const std::vector<float> w = {1.0f, 1.0f};
  const std::vector<uint8_t> legal = {kAll, kAll};
  const std::vector<uint8_t> active = {1, 0};
  const QRow got = IntermediateValues(q, w, legal, active, 0);
  EXPECT_FLOAT_EQ(got[3], 4.0f);
}

TEST(LostUavMove, PicksTheFormulasArgmax) {
  // N = 2: (2 Q + q_int) / 2 = up 1.0, down 1.25, left 0, right 0.5 -> down, although Q alone
  // picks up and q_int alone picks right.
  const QRow own = {1.0f, 0.8f, 0.0f, 0.0f};
  const QRow q_int = {0.0f, 0.9f, 0.0f, 1.0f};
  EXPECT_EQ(GreedyMove(own, kAll), Move::kUp);
  EXPECT_EQ(GreedyMove(q_int, kAll), Move::kRight);
  EXPECT_EQ(LostUavMove(own, q_int, 2, kAll), Move::kDown);
  // N weighs the own values: with N = 10 the own argmax wins.
  EXPECT_EQ(LostUavMove(own, q_int, 10, kAll), Move::kUp);
}

TEST(LostUavMove, RespectsTheLegalMask) {
  const QRow own = {1.0f, 0.8f, 0.0f, 0.0f};
  const QRow q_int = {0.0f, 0.9f, 0.0f, 1.0f};
  EXPECT_EQ(LostUavMove(own, q_int, 2, 0b1101), Move::kUp);     // down masked
  EXPECT_EQ(LostUavMove(own, q_int, 2, 0b1100), Move::kRight);  // only left, right
}

TEST(LostUavMove, WithoutAnyQIntItIsGreedy) {
  const QRow own = {0.2f, -0.4f, 0.7f, 0.1f};
  EXPECT_EQ(LostUavMove(own, QRow{}, 3, kAll), Move::kLeft);
}

}  // namespace
}  // namespace sert::fault
