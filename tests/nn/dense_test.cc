// Dense layer: initialisation, finite-difference gradients for each activation, batch
// handling, and the sparse input path against the dense one (DESIGN.md §4).
#include "sert/nn/dense.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grad_check.h"
#include "test_util.h"

namespace sert::nn {
namespace {

using testutil::CheckGradient;
using testutil::ExpectFewSkips;
using testutil::Probe;
using testutil::RandomMatrix;
using testutil::RandomPlanes;
using testutil::ScaledError;

TEST(Dense, InitialisesLikeTorchLinear) {
  ParamStore store;
  Rng rng(7);
  Dense layer(store, "fc", 100, 50, Activation::kRelu, 4, rng);
  const float bound = 1.0f / std::sqrt(100.0f);  // U(−1/√in, 1/√in)
  const auto w = layer.Weight();
  EXPECT_LE(w.maxCoeff(), bound);
  EXPECT_GE(w.minCoeff(), -bound);
  EXPECT_GT(w.maxCoeff(), 0.95f * bound);
  EXPECT_LT(w.minCoeff(), -0.95f * bound);
  EXPECT_NEAR(w.mean(), 0.0f, 0.01f);
  // Var of U(−a, a) is a²/3.
  EXPECT_NEAR(w.array().square().mean(), bound * bound / 3, 0.05f * bound * bound);
  EXPECT_LE(layer.Bias().cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(layer.Bias().cwiseAbs().maxCoeff(), 0.5f * bound);
  ASSERT_NE(store.Find("fc.weight"), nullptr);
  EXPECT_EQ(store.Find("fc.weight")->shape, (std::vector<int64_t>{50, 100}));
  EXPECT_EQ(store.Find("fc.bias")->shape, (std::vector<int64_t>{50}));
}

TEST(Dense, SameSeedSameWeightsOtherSeedOther) {
  ParamStore a, b, c;
  Rng ra(3), rb(3), rc(4);
  Dense la(a, "fc", 9, 5, Activation::kIdentity, 2, ra);
  Dense lb(b, "fc", 9, 5, Activation::kIdentity, 2, rb);
  Dense lc(c, "fc", 9, 5, Activation::kIdentity, 2, rc);
  EXPECT_EQ(a.Values(), b.Values());
  EXPECT_NE(a.Values(), c.Values());
}

TEST(Dense, ForwardComputesActivationOfAffineMap) {
  ParamStore store;
  Rng rng(1);
  for (Activation act : {Activation::kIdentity, Activation::kRelu, Activation::kElu}) {
    Dense layer(store, std::string("fc_") + std::string(ActivationName(act)), 6, 4, act, 8, rng);
    const Matrix x = RandomMatrix(6, 5, rng, 2.0f);
    const Matrix y = layer.Forward(x);
    ASSERT_EQ(y.rows(), 4);
    ASSERT_EQ(y.cols(), 5);
    for (int b = 0; b < 5; ++b) {
      for (int o = 0; o < 4; ++o) {
        double z = layer.Bias()(o);
        for (int i = 0; i < 6; ++i) z += double(layer.Weight()(o, i)) * x(i, b);
        const double want = act == Activation::kIdentity ? z
                            : act == Activation::kRelu   ? std::max(z, 0.0)
                                                         : (z > 0 ? z : std::expm1(z));
        EXPECT_NEAR(y(o, b), want, 1e-5) << ActivationName(act);
      }
    }
  }
}

// ∂L/∂W, ∂L/∂b and ∂L/∂X against central differences for L = Σ c ⊙ f(W·X + b).
void CheckDenseGradients(Activation act, uint64_t seed) {
  ParamStore store;
  Rng rng(seed);
  const int in = 7, out = 5, batch = 6;
  Dense layer(store, "fc", in, out, act, 8, rng);
  Matrix x = RandomMatrix(in, batch, rng, 1.5f);
  const Matrix c = RandomMatrix(out, batch, rng);

  store.ZeroGrad();
  layer.Forward(x);
  layer.Backward(c, /*want_input_grad=*/true);
  const Vector grads = store.Grads();
  const Matrix dx = layer.InputGrad();

  auto loss = [&] { return Probe(layer.Forward(x), c); };
  const std::string what = std::string(ActivationName(act));
  const auto sp =
      CheckGradient(what + " params", store.Values().data(), grads.data(), store.Size(), loss);
  ExpectFewSkips(sp, what + " params");
  const auto sx = CheckGradient(what + " input", x.data(), dx.data(), x.size(), loss);
  ExpectFewSkips(sx, what + " input");
}

TEST(Dense, GradientsMatchFiniteDifferencesIdentity) {
  CheckDenseGradients(Activation::kIdentity, 11);
}
TEST(Dense, GradientsMatchFiniteDifferencesRelu) { CheckDenseGradients(Activation::kRelu, 12); }
TEST(Dense, GradientsMatchFiniteDifferencesElu) { CheckDenseGradients(Activation::kElu, 13); }

TEST(Dense, BackwardAccumulatesAndSkipsInputGradWhenNotWanted) {
  ParamStore store;
  Rng rng(5);
  Dense layer(store, "fc", 4, 3, Activation::kIdentity, 4, rng);
  const Matrix x = RandomMatrix(4, 2, rng);
  const Matrix c = RandomMatrix(3, 2, rng);
  store.ZeroGrad();
  layer.Forward(x);
  layer.Backward(c, true);
  const Vector once = store.Grads();
  layer.Backward(c, false);
  EXPECT_TRUE(store.Grads().isApprox(2 * once));
  // For the identity, dW = c·xᵀ and db = Σ_b c.
  EXPECT_TRUE(layer.WeightGrad().isApprox(2 * c * x.transpose()));
  EXPECT_TRUE(layer.BiasGrad().isApprox(2 * c.rowwise().sum()));
}

TEST(Dense, BatchSmallerThanMaxUsesOnlyItsColumns) {
  ParamStore store;
  Rng rng(8);
  Dense layer(store, "fc", 5, 3, Activation::kRelu, 16, rng);
  const Matrix x = RandomMatrix(5, 16, rng);
  const Matrix full = layer.Forward(x);
  const Matrix part = layer.Forward(x.leftCols(3));
  EXPECT_EQ(part.cols(), 3);
  EXPECT_TRUE(part.isApprox(full.leftCols(3)));
}

// Sparse path == dense path (to float rounding) for output, dW, db and dX, over shapes that
// hit every chunk size (64, 32, 16, 8 and the tail) and batches across a 64-sample word.
TEST(Dense, SparsePathMatchesDensePath) {
  struct Case {
    int in, out, batch, max_batch;
    double density;
  };
  const Case cases[] = {{125, 128, 64, 64, 0.1}, {1125, 128, 64, 64, 0.05}, {37, 77, 1, 64, 0.3},
                        {90, 13, 65, 130, 0.2},  {200, 256, 130, 130, 0.6}, {9, 5, 7, 8, 0.0}};
  for (const Case& k : cases) {
    SCOPED_TRACE(::testing::Message() << "in " << k.in << " out " << k.out << " batch " << k.batch);
    ParamStore ds, ss;
    Rng r1(21), r2(21), rx(22);
    Dense dense(ds, "fc", k.in, k.out, Activation::kRelu, k.max_batch, r1);
    Dense sparse(ss, "fc", k.in, k.out, Activation::kRelu, k.max_batch, r2);
    sparse.SetSparseInput(SparseInput::kOn);
    Matrix x = RandomPlanes(k.in, k.batch, k.density, rx);
    // Observations end with scalars that are not 0/1.
    x.bottomRows(2) = RandomMatrix(2, k.batch, rx);
    const Matrix c = RandomMatrix(k.out, k.batch, rx);

    ds.ZeroGrad();
    ss.ZeroGrad();
    const Matrix yd = dense.Forward(x);
    const Matrix ys = sparse.Forward(x);
    EXPECT_FALSE(dense.LastForwardSparse());
    EXPECT_TRUE(sparse.LastForwardSparse());
    EXPECT_LE(ScaledError(ys, yd, 1e-5, 1e-5), 1.0);
    dense.Backward(c, true);
    sparse.Backward(c, true);
    EXPECT_LE(ScaledError(ss.Grads(), ds.Grads(), 1e-5, 1e-5), 1.0);
    EXPECT_LE(ScaledError(sparse.InputGrad(), dense.InputGrad(), 1e-5, 1e-5), 1.0);
  }
}

TEST(Dense, SparseInputFromAColumnBlockWithStride) {
  ParamStore ds, ss;
  Rng r1(2), r2(2), rx(3);
  Dense dense(ds, "fc", 30, 20, Activation::kIdentity, 8, r1);
  Dense sparse(ss, "fc", 30, 20, Activation::kIdentity, 8, r2);
  sparse.SetSparseInput(SparseInput::kOn);
  const Matrix big = RandomPlanes(50, 8, 0.2, rx);
  const auto x = big.topRows(30);  // outer stride 50
  const Matrix c = RandomMatrix(20, 8, rx);
  ds.ZeroGrad();
  ss.ZeroGrad();
  EXPECT_LE(ScaledError(sparse.Forward(x), dense.Forward(x), 1e-5, 1e-5), 1.0);
  dense.Backward(c, false);
  sparse.Backward(c, false);
  EXPECT_LE(ScaledError(ss.Grads(), ds.Grads(), 1e-5, 1e-5), 1.0);
  // And both against the definition.
  EXPECT_TRUE(sparse.Forward(x).isApprox((dense.Weight() * x).colwise() + dense.Bias(), 1e-5f));
}

TEST(Dense, AutoModeFollowsDensity) {
  ParamStore store;
  Rng rng(4);
  Dense layer(store, "fc", 200, 16, Activation::kRelu, 32, rng);
  layer.SetSparseInput(SparseInput::kAuto, 0.35f);
  layer.Forward(RandomPlanes(200, 32, 0.1, rng));
  EXPECT_TRUE(layer.LastForwardSparse());
  layer.Forward(RandomPlanes(200, 32, 0.7, rng));
  EXPECT_FALSE(layer.LastForwardSparse());
  layer.SetSparseInput(SparseInput::kOff);
  layer.Forward(RandomPlanes(200, 32, 0.01, rng));
  EXPECT_FALSE(layer.LastForwardSparse());
}

TEST(Dense, SparseGradientsMatchFiniteDifferences) {
  ParamStore store;
  Rng rng(31);
  Dense layer(store, "fc", 40, 6, Activation::kRelu, 8, rng);
  layer.SetSparseInput(SparseInput::kOn);
  Matrix x = RandomPlanes(40, 8, 0.2, rng);
  const Matrix c = RandomMatrix(6, 8, rng);
  store.ZeroGrad();
  layer.Forward(x);
  layer.Backward(c, false);
  const Vector grads = store.Grads();
  const auto s = CheckGradient("sparse params", store.Values().data(), grads.data(), store.Size(),
                               [&] { return Probe(layer.Forward(x), c); });
  ExpectFewSkips(s, "sparse params");
}

TEST(SparseInputPattern, CountsNonzerosIncludingNaN) {
  Matrix x = Matrix::Zero(19, 3);
  x(0, 0) = 1;
  x(18, 2) = -2;
  x(9, 1) = std::nanf("");
  EXPECT_EQ(SparseInputPattern::CountNonzeros(x), 3);
}

}  // namespace
}  // namespace sert::nn
