// MLP: layer layout and naming, finite-difference gradients through the stack (with and
// without the sparse first layer), and determinism from the seed (DESIGN.md §4).
#include "sert/nn/mlp.h"

#include <gtest/gtest.h>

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

TEST(Mlp, RegistersLayersInOrderWithTorchShapes) {
  ParamStore store;
  Mlp q(store, "q", {125, 128, 64, 4}, 64, 1);
  ASSERT_EQ(q.NumLayers(), 3);
  EXPECT_EQ(q.InputSize(), 125);
  EXPECT_EQ(q.OutputSize(), 4);
  const std::vector<std::string> names = {"q.0.weight", "q.0.bias",   "q.1.weight",
                                          "q.1.bias",   "q.2.weight", "q.2.bias"};
  ASSERT_EQ(store.Tensors().size(), names.size());
  for (size_t k = 0; k < names.size(); ++k) EXPECT_EQ(store.Tensors()[k].name, names[k]);
  EXPECT_EQ(store.Find("q.1.weight")->shape, (std::vector<int64_t>{64, 128}));
  EXPECT_EQ(q.ParamBegin(), 0u);
  EXPECT_EQ(q.ParamEnd(), store.Size());
  EXPECT_EQ(q.Layer(0).activation(), Activation::kRelu);
  EXPECT_EQ(q.Layer(2).activation(), Activation::kIdentity);
}

TEST(Mlp, ForwardIsTheCompositionOfItsLayers) {
  ParamStore store;
  Mlp net(store, "net", {6, 9, 3}, 4, 2);
  Rng rng(3);
  const Matrix x = RandomMatrix(6, 4, rng);
  const Matrix y = net.Forward(x);
  const Matrix h = ((net.Layer(0).Weight() * x).colwise() + net.Layer(0).Bias()).cwiseMax(0.0f);
  const Matrix want = (net.Layer(1).Weight() * h).colwise() + net.Layer(1).Bias();
  EXPECT_TRUE(y.isApprox(want, 1e-5f));
}

TEST(Mlp, SameSeedSameNetwork) {
  ParamStore a, b, c;
  Mlp na(a, "q", {10, 8, 4}, 2, 42);
  Mlp nb(b, "q", {10, 8, 4}, 2, 42);
  Mlp nc(c, "q", {10, 8, 4}, 2, 43);
  EXPECT_EQ(a.Values(), b.Values());
  EXPECT_NE(a.Values(), c.Values());
}

void CheckMlpGradients(MlpOptions options, bool planes, uint64_t seed) {
  ParamStore store;
  const int in = planes ? 30 : 6;
  Mlp net(store, "net", {in, 8, 7, 3}, 5, seed, options);
  Rng rng(seed + 100);
  Matrix x = planes ? RandomPlanes(in, 5, 0.2, rng) : RandomMatrix(in, 5, rng, 1.5f);
  const Matrix c = RandomMatrix(3, 5, rng);
  store.ZeroGrad();
  net.Forward(x);
  net.Backward(c, /*want_input_grad=*/true);
  const Vector grads = store.Grads();
  const Matrix dx = net.InputGrad();
  auto loss = [&] { return Probe(net.Forward(x), c); };
  const auto sp =
      CheckGradient("mlp params", store.Values().data(), grads.data(), store.Size(), loss);
  ExpectFewSkips(sp, "mlp params");
  // On the sparse path a perturbed zero input becomes a nonzero of the next pattern.
  const auto sx = CheckGradient("mlp input", x.data(), dx.data(), x.size(), loss);
  ExpectFewSkips(sx, "mlp input");
}

TEST(Mlp, GradientsMatchFiniteDifferences) { CheckMlpGradients({}, false, 1); }

TEST(Mlp, GradientsMatchFiniteDifferencesWithReluOutputAndElu) {
  CheckMlpGradients({.hidden = Activation::kElu, .output = Activation::kRelu}, false, 2);
}

TEST(Mlp, GradientsMatchFiniteDifferencesOnSparsePath) {
  CheckMlpGradients({.sparse_input = SparseInput::kOn}, true, 3);
}

// The output prior adds prior_weight times the input rows it names to the outputs; the
// parameter gradients are those without it, and both gradients match finite differences.
TEST(Mlp, TheOutputPriorAddsItsInputRowsAndKeepsTheGradients) {
  CheckMlpGradients({.prior_offset = 2, .prior_weight = 0.7f}, false, 1);
  ParamStore a, b;
  Mlp plain(a, "q", {6, 8, 3}, 4, 5);
  Mlp prior(b, "q", {6, 8, 3}, 4, 5, {.prior_offset = 1, .prior_weight = 0.5f});
  Rng rng(6);
  const Matrix x = RandomMatrix(6, 4, rng);
  const Matrix want = Matrix(plain.Forward(x)) + 0.5f * x.middleRows(1, 3);
  EXPECT_TRUE(Matrix(prior.Forward(x)).isApprox(want, 1e-6f));
  const Matrix c = RandomMatrix(3, 4, rng);
  a.ZeroGrad();
  b.ZeroGrad();
  plain.Forward(x);
  plain.Backward(c);
  prior.Forward(x);
  prior.Backward(c);
  EXPECT_EQ(a.Grads(), b.Grads());
}

// SetOutputPrior gives a network built without the prior the outputs of one built with it
// (the same weights), and weight 0 takes it away again.
TEST(Mlp, SetOutputPriorReplacesTheBuiltPrior) {
  ParamStore a, b;
  Mlp built(a, "q", {6, 8, 3}, 4, 5, {.prior_offset = 1, .prior_weight = 0.5f});
  Mlp later(b, "q", {6, 8, 3}, 4, 5);
  Rng rng(7);
  const Matrix x = RandomMatrix(6, 4, rng);
  const Matrix plain = later.Forward(x);
  later.SetOutputPrior(1, 0.5f);
  EXPECT_FLOAT_EQ(later.OutputPriorWeight(), 0.5f);
  EXPECT_EQ(Matrix(later.Forward(x)), Matrix(built.Forward(x)));
  built.SetOutputPrior(1, 0);
  EXPECT_EQ(Matrix(built.Forward(x)), plain);
}

TEST(Mlp, SparseAndDenseFirstLayerAgree) {
  ParamStore ds, ss;
  Mlp dense(ds, "q", {1125, 128, 64, 4}, 64, 9, {.sparse_input = SparseInput::kOff});
  Mlp sparse(ss, "q", {1125, 128, 64, 4}, 64, 9, {.sparse_input = SparseInput::kOn});
  Rng rng(10);
  const Matrix x = RandomPlanes(1125, 64, 0.1, rng);
  const Matrix c = RandomMatrix(4, 64, rng);
  ds.ZeroGrad();
  ss.ZeroGrad();
  EXPECT_LE(ScaledError(sparse.Forward(x), dense.Forward(x), 1e-5, 1e-5), 1.0);
  dense.Backward(c);
  sparse.Backward(c);
  EXPECT_LE(ScaledError(ss.Grads(), ds.Grads(), 1e-5, 1e-6), 1.0);
}

}  // namespace
}  // namespace sert::nn
