// Adam against a hand-computed example (identical to torch.optim.Adam), per-group learning
// rates and gradient clipping (DESIGN.md §4, paper Table 1).
#include "sert/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sert/core/error.h"

namespace sert::nn {
namespace {

// Two tensors in two groups: p (lr 0.1) and q (lr 0.01).
struct TwoGroups {
  ParamStore store;
  size_t p = store.AddVector("p", 3);
  size_t q = store.AddVector("q", 1);
  TwoGroups() {
    store.AddGroup("fast", p, p + 3);
    store.AddGroup("slow", q, q + 1);
    store.ValueVector(p, 3) << 1.0f, -2.0f, 0.5f;
    store.ValueVector(q, 1) << 3.0f;
  }
  void SetGrads(std::initializer_list<float> gp, float gq) {
    store.ZeroGrad();
    std::copy(gp.begin(), gp.end(), store.Grads().data() + p);
    store.Grads()(static_cast<Eigen::Index>(q)) = gq;
  }
};

// Step 1: m = 0.1·g, v = 0.001·g², m̂ = g, v̂ = g², so p ← p − lr·g/(|g| + ε) ≈ p − lr·sign(g)
// (and no change where g = 0).
// Step 2 for p[0] (g1 = 0.5, g2 = 0.2): m = 0.9·0.05 + 0.1·0.2 = 0.065,
// v = 0.999·0.00025 + 0.001·0.04 = 0.00028975, m̂ = 0.065/0.19 = 0.342105,
// v̂ = 0.00028975/0.001999 = 0.144947, p = 0.9 − 0.1·0.342105/0.380719 = 0.810142.
// All values agree with torch.optim.Adam([{p, lr 0.1}, {q, lr 0.01}]) to float precision.
TEST(Adam, MatchesHandComputedTwoSteps) {
  TwoGroups t;
  Adam adam(t.store, {.lr = 0.5f, .group_lr = {{"fast", 0.1f}, {"slow", 0.01f}}});
  t.SetGrads({0.5f, -0.1f, 0.0f}, 2.0f);
  adam.Step();
  EXPECT_NEAR(t.store.Values()(0), 0.9f, 1e-6);
  EXPECT_NEAR(t.store.Values()(1), -1.9f, 1e-6);
  EXPECT_EQ(t.store.Values()(2), 0.5f);
  EXPECT_NEAR(t.store.Values()(static_cast<Eigen::Index>(t.q)), 2.99f, 1e-6);

  t.SetGrads({0.2f, 0.3f, -1.0f}, -1.0f);
  adam.Step();
  EXPECT_EQ(adam.StepCount(), 2);
  EXPECT_NEAR(t.store.Values()(0), 0.8101425f, 2e-7);
  EXPECT_NEAR(t.store.Values()(1), -1.9494189f, 2e-7);
  EXPECT_NEAR(t.store.Values()(2), 0.5744137f, 2e-7);
  EXPECT_NEAR(t.store.Values()(static_cast<Eigen::Index>(t.q)), 2.9873366f, 2e-7);
  // The moments after two steps, by the update rule.
  EXPECT_NEAR(adam.FirstMoment()(0), 0.065f, 2e-8);
  EXPECT_NEAR(adam.SecondMoment()(0), 0.00028975f, 1e-10);
}

TEST(Adam, UngroupedParametersUseTheDefaultRate) {
  ParamStore store;
  const size_t a = store.AddVector("a", 2);
  const size_t b = store.AddVector("b", 2);
  store.AddGroup("b", b, b + 2);
  Adam adam(store, {.lr = 0.2f, .group_lr = {{"b", 0.05f}}});
  store.Grads().setConstant(1.0f);
  adam.Step();
  // First step moves each parameter by lr·g/(|g| + ε).
  EXPECT_NEAR(store.Values()(static_cast<Eigen::Index>(a)), -0.2f, 1e-6);
  EXPECT_NEAR(store.Values()(static_cast<Eigen::Index>(b)), -0.05f, 1e-6);
  adam.SetGroupLearningRate("b", 0.5f);
  adam.SetLearningRate(0.01f);
  store.ZeroGrad();
  store.Grads().setConstant(1.0f);
  adam.Step();  // constant gradient: the bias-corrected step is lr again
  EXPECT_NEAR(store.Values()(static_cast<Eigen::Index>(a)), -0.21f, 1e-6);
  EXPECT_NEAR(store.Values()(static_cast<Eigen::Index>(b)), -0.55f, 1e-6);
}

TEST(Adam, ClipsTheGlobalGradientNorm) {
  ParamStore store;
  store.AddVector("a", 2);
  Adam adam(store, {.lr = 0.1f, .max_grad_norm = 1.0f});
  store.Grads() << 3.0f, 4.0f;  // norm 5
  adam.Step();
  EXPECT_NEAR(adam.LastGradNorm(), 5.0f, 1e-6);
  EXPECT_NEAR(store.Grads()(0), 0.6f, 1e-6);
  EXPECT_NEAR(store.Grads()(1), 0.8f, 1e-6);
  store.Grads() << 0.3f, 0.4f;  // under the limit: untouched
  adam.Step();
  EXPECT_FLOAT_EQ(store.Grads()(0), 0.3f);
}

TEST(Adam, RejectsBadOptions) {
  ParamStore store;
  store.AddVector("a", 2);
  EXPECT_THROW(Adam(store, {.lr = 0.0f}), InputError);
  EXPECT_THROW(Adam(store, {.beta1 = 1.0}), InputError);
  EXPECT_THROW(Adam(store, {.beta2 = -0.1}), InputError);
  EXPECT_THROW(Adam(store, {.eps = 0.0f}), InputError);
  EXPECT_THROW((Adam(store, {.group_lr = {{"missing", 0.1f}}})), InputError);
  Adam ok(store, {});
  EXPECT_THROW(ok.SetGroupLearningRate("missing", 0.1f), InputError);
  EXPECT_THROW(ok.SetLearningRate(std::nanf("")), InputError);
}

}  // namespace
}  // namespace sert::nn
