// TD losses, action gather/scatter and masked max (DESIGN.md §4).
#include "sert/nn/loss.h"

#include <gtest/gtest.h>

#include <vector>

#include "grad_check.h"
#include "test_util.h"

namespace sert::nn {
namespace {

TEST(Loss, MseIsTheBatchMeanWithItsGradient) {
  const std::vector<float> pred = {1.0f, 2.0f, -1.0f, 0.5f};
  const std::vector<float> target = {0.0f, 2.0f, 1.0f, 1.0f};
  std::vector<float> grad(4);
  // (1 + 0 + 4 + 0.25) / 4
  EXPECT_FLOAT_EQ(MseLoss(pred, target, grad), 1.3125f);
  EXPECT_FLOAT_EQ(grad[0], 0.5f);  // 2·1/4
  EXPECT_FLOAT_EQ(grad[1], 0.0f);
  EXPECT_FLOAT_EQ(grad[2], -1.0f);
  EXPECT_FLOAT_EQ(grad[3], -0.25f);
  EXPECT_FLOAT_EQ(MseLoss(pred, target, {}), 1.3125f);
}

TEST(Loss, HuberIsSmoothL1) {
  const std::vector<float> pred = {0.5f, 3.0f, -2.0f, 1.0f};
  const std::vector<float> target = {0.0f, 0.0f, 0.0f, 0.0f};
  std::vector<float> grad(4);
  // 0.125 + 2.5 + 1.5 + 0.5, mean
  EXPECT_FLOAT_EQ(HuberLoss(pred, target, grad), 4.625f / 4);
  EXPECT_FLOAT_EQ(grad[0], 0.125f);
  EXPECT_FLOAT_EQ(grad[1], 0.25f);
  EXPECT_FLOAT_EQ(grad[2], -0.25f);
  EXPECT_FLOAT_EQ(grad[3], 0.25f);
  EXPECT_FLOAT_EQ(ComputeLoss(TdLoss::kHuber, pred, target, {}), 4.625f / 4);
}

TEST(Loss, GatherAndScatterTakenActions) {
  Matrix q(3, 4);
  q << 1, 2, 3, 4,  //
      5, 6, 7, 8,   //
      9, 10, 11, 12;
  const std::vector<int32_t> actions = {0, 2, 1, 2};
  std::vector<float> taken(4);
  GatherActions(q, actions, taken);
  EXPECT_EQ(taken, (std::vector<float>{1, 10, 7, 12}));
  Matrix dq = Matrix::Constant(3, 4, 9.0f);
  ScatterActions(std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}, actions, dq);
  Matrix want = Matrix::Zero(3, 4);
  want(0, 0) = 0.1f;
  want(2, 1) = 0.2f;
  want(1, 2) = 0.3f;
  want(2, 3) = 0.4f;
  EXPECT_EQ(dq, want);
}

// The chain Q → gather → loss → scatter against finite differences of the loss in Q.
void CheckLossChain(TdLoss kind) {
  Rng rng(5);
  Matrix q = testutil::RandomMatrix(4, 6, rng, 2.0f);
  const std::vector<int32_t> actions = {3, 0, 1, 1, 2, 0};
  const std::vector<float> target = {0.5f, -1.0f, 2.0f, 0.0f, -3.0f, 1.0f};
  std::vector<float> taken(6), grad(6);
  GatherActions(q, actions, taken);
  ComputeLoss(kind, taken, target, grad);
  Matrix dq(4, 6);
  ScatterActions(grad, actions, dq);
  auto loss = [&] {
    std::vector<float> t(6);
    GatherActions(q, actions, t);
    return static_cast<double>(ComputeLoss(kind, t, target, {}));
  };
  const auto s = testutil::CheckGradient("dQ", q.data(), dq.data(), q.size(), loss,
                                         {.h = 1e-3, .rtol = 1e-3, .atol = 1e-4});
  testutil::ExpectFewSkips(s, "dQ");
}

TEST(Loss, MseChainMatchesFiniteDifferences) { CheckLossChain(TdLoss::kMse); }
TEST(Loss, HuberChainMatchesFiniteDifferences) { CheckLossChain(TdLoss::kHuber); }

TEST(Loss, MaxOverActionsWithAndWithoutMask) {
  Matrix q(4, 3);
  q << 1, -5, 0,  //
      7, -1, 0,   //
      3, -2, 2,   //
      7, -9, 1;
  std::vector<float> best(3);
  std::vector<int32_t> arg(3);
  MaxOverActions(q, best, arg);
  EXPECT_EQ(best, (std::vector<float>{7, -1, 2}));
  EXPECT_EQ(arg, (std::vector<int32_t>{1, 1, 2}));  // first of a tie
  MaskMatrix mask = MaskMatrix::Ones(4, 3);
  mask(1, 0) = 0;
  mask(1, 1) = 0;
  mask(2, 1) = 0;
  mask(0, 1) = 0;
  mask(2, 2) = 0;
  const ConstMaskRef m(mask);
  MaxOverActions(q, &m, best, arg);
  EXPECT_EQ(best, (std::vector<float>{7, -9, 1}));
  EXPECT_EQ(arg, (std::vector<int32_t>{3, 3, 3}));
  mask.col(0).setZero();
  const ConstMaskRef none(mask);
  EXPECT_THROW(MaxOverActions(q, &none, best), std::logic_error);
}

}  // namespace
}  // namespace sert::nn
