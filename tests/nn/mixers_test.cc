// Mixers: finite-difference gradients with respect to the agent values and the parameters,
// non-negative SERT weights and the exact joint max they allow, parameter groups, and the
// VDN sum (DESIGN.md §4, paper §4.1.1).
#include "sert/nn/mixers.h"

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

// L = Σ c ⊙ Q_tot; checks ∂L/∂qs and ∂L/∂params.
void CheckMixerGradients(Mixer& mixer, ParamStore* store, int batch, uint64_t seed) {
  Rng rng(seed);
  Matrix qs = RandomMatrix(mixer.NumAgents(), batch, rng, 2.0f);
  Matrix state = RandomMatrix(mixer.StateSize(), batch, rng);
  const Matrix c = RandomMatrix(1, batch, rng);
  if (store != nullptr) store->ZeroGrad();
  mixer.Forward(qs, state);
  const Matrix dqs = mixer.Backward(c);
  auto loss = [&] { return Probe(mixer.Forward(qs, state), c); };
  const auto sq = CheckGradient("dqs", qs.data(), dqs.data(), qs.size(), loss);
  ExpectFewSkips(sq, "dqs");
  if (store != nullptr) {
    const Vector grads = store->Grads();
    const auto sp =
        CheckGradient("mixer params", store->Values().data(), grads.data(), store->Size(), loss);
    ExpectFewSkips(sp, "mixer params");
  }
}

TEST(SertMixer, GradientsMatchFiniteDifferences) {
  ParamStore store;
  SertMixer mixer(store, "mix", 3, 7, 8, 5, {.hidden = 16});
  CheckMixerGradients(mixer, &store, 6, 1);
}

TEST(QmixMixer, GradientsMatchFiniteDifferences) {
  ParamStore store;
  QmixMixer mixer(store, "mix", 3, 7, 8, 6, /*embed=*/5);
  CheckMixerGradients(mixer, &store, 6, 2);
}

TEST(VdnMixer, IsTheSumAndPassesGradientsThrough) {
  VdnMixer mixer(3, 4, 8);
  Rng rng(3);
  const Matrix qs = RandomMatrix(3, 5, rng);
  const Matrix state = RandomMatrix(4, 5, rng);
  EXPECT_TRUE(Matrix(mixer.Forward(qs, state)).isApprox(qs.colwise().sum()));
  const Matrix g = RandomMatrix(1, 5, rng);
  const Matrix dqs = mixer.Backward(g);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Matrix(dqs.row(i)), g);
  CheckMixerGradients(mixer, nullptr, 5, 4);
}

TEST(SertMixer, MixesWithNonNegativeStateWeights) {
  ParamStore store;
  const int n = 4, s = 3 * 25 + 1;
  SertMixer mixer(store, "mix", n, s, 16, 7);
  Rng rng(8);
  const Matrix qs = RandomMatrix(n, 16, rng, 3.0f);
  const Matrix state = RandomPlanes(s, 16, 0.2, rng);
  const Matrix qtot = mixer.Forward(qs, state);
  const Matrix w = mixer.Weights();
  ASSERT_EQ(w.rows(), n);
  EXPECT_GE(w.minCoeff(), 0.0f);
  EXPECT_GT(w.maxCoeff(), 0.0f);
  EXPECT_TRUE(qtot.isApprox((w.array() * qs.array()).colwise().sum().matrix(), 1e-6f));
  EXPECT_TRUE(Matrix(mixer.ComputeWeights(state)).isApprox(w));
  // The hypernetwork: S → 256 → 256 → N with ReLU on the output layer too.
  EXPECT_EQ(mixer.Hypernet().Sizes(), (std::vector<int>{s, 256, 256, n}));
  EXPECT_EQ(mixer.Hypernet().Layer(2).activation(), Activation::kRelu);
}

// With w ≥ 0, max over joint actions of Σ_i w_i Q_i(a_i) = Σ_i w_i max_a Q_i(a).
TEST(SertMixer, JointMaxIsTheWeightedSumOfPerAgentMaxima) {
  ParamStore store;
  const int n = 2, actions = 4, s = 10, batch = 5;
  SertMixer mixer(store, "mix", n, s, batch, 9, {.hidden = 32});
  Rng rng(10);
  const Matrix q0 = RandomMatrix(actions, batch, rng);
  const Matrix q1 = RandomMatrix(actions, batch, rng);
  const Matrix state = RandomMatrix(s, batch, rng);
  Matrix best = Matrix::Constant(1, batch, -1e30f);
  for (int a0 = 0; a0 < actions; ++a0) {
    for (int a1 = 0; a1 < actions; ++a1) {
      Matrix qs(n, batch);
      qs.row(0) = q0.row(a0);
      qs.row(1) = q1.row(a1);
      best = best.cwiseMax(Matrix(mixer.Forward(qs, state)));
    }
  }
  Matrix maxima(n, batch);
  maxima.row(0) = q0.colwise().maxCoeff();
  maxima.row(1) = q1.colwise().maxCoeff();
  EXPECT_TRUE(Matrix(mixer.Forward(maxima, state)).isApprox(best, 1e-6f));
}

TEST(SertMixer, RegistersHiddenAndOutputGroups) {
  ParamStore store;
  store.AddVector("other", 3);  // the mixer need not be alone in its store
  SertMixer mixer(store, "mix", 3, 12, 4, 1);
  const ParamGroup* hidden = store.FindGroup("mix.hidden");
  const ParamGroup* output = store.FindGroup("mix.output");
  ASSERT_NE(hidden, nullptr);
  ASSERT_NE(output, nullptr);
  EXPECT_EQ(hidden->end, output->begin);
  EXPECT_EQ(hidden->begin, store.Find("mix.hyper.0.weight")->offset);
  EXPECT_EQ(output->begin, store.Find("mix.hyper.2.weight")->offset);
  EXPECT_EQ(output->end, store.Size());
  const auto lrs = mixer.GroupLearningRates();
  EXPECT_FLOAT_EQ(lrs.at("mix.hidden"), 3e-4f);
  EXPECT_FLOAT_EQ(lrs.at("mix.output"), 8e-4f);
}

TEST(QmixMixer, IsMonotonicInEachAgentValue) {
  ParamStore store;
  QmixMixer mixer(store, "mix", 3, 8, 32, 11);
  Rng rng(12);
  Matrix qs = RandomMatrix(3, 32, rng, 2.0f);
  const Matrix state = RandomMatrix(8, 32, rng);
  const Matrix base = mixer.Forward(qs, state);
  EXPECT_GE(mixer.W1().minCoeff(), 0.0f);
  EXPECT_GE(mixer.WFinal().minCoeff(), 0.0f);
  for (int i = 0; i < 3; ++i) {
    Matrix up = qs;
    up.row(i).array() += 0.5f;
    EXPECT_TRUE((Matrix(mixer.Forward(up, state)).array() >= base.array()).all()) << i;
  }
}

TEST(MakeMixer, BuildsEachKind) {
  ParamStore store;
  EXPECT_NE(dynamic_cast<SertMixer*>(MakeMixer(MixerKind::kSert, store, "a", 2, 5, 4, 1).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<QmixMixer*>(MakeMixer(MixerKind::kQmix, store, "b", 2, 5, 4, 1).get()),
            nullptr);
  const auto vdn = MakeMixer(MixerKind::kVdn, store, "c", 2, 5, 4, 1);
  EXPECT_NE(dynamic_cast<VdnMixer*>(vdn.get()), nullptr);
  EXPECT_EQ(vdn->NumAgents(), 2);
}

}  // namespace
}  // namespace sert::nn
