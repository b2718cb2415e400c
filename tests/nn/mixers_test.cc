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

// Per-UAV weights: a state of head 4, 3 slots of 2 and tail 1; the hypernetwork reads 7.
TEST(SertMixer, PerAgentGradientsMatchFiniteDifferences) {
  ParamStore store;
  SertMixer mixer(store, "mix", 3, 4 + 3 * 2 + 1, 8, 5,
                  {.hidden = 16, .per_agent_offset = 4, .per_agent_width = 2});
  EXPECT_EQ(mixer.Hypernet().Sizes(), (std::vector<int>{7, 16, 16, 1}));
  CheckMixerGradients(mixer, &store, 6, 1);
}

// Each UAV's weight is the one network on (head, its slot, tail): the same parameters weigh a
// fleet of 2 as they weigh those two slots in a fleet of 4, and swapping two slots swaps their
// weights.
TEST(SertMixer, PerAgentWeightsReadOnlyTheirOwnSlot) {
  const int head = 5, p = 3, tail = 2, batch = 4;
  const SertMixerOptions o{.hidden = 16, .per_agent_offset = head, .per_agent_width = p};
  ParamStore store4, store2;
  SertMixer four(store4, "mix", 4, head + 4 * p + tail, batch, 11, o);
  SertMixer two(store2, "mix", 2, head + 2 * p + tail, batch, 11, o);
  ASSERT_EQ(store4.Values(), store2.Values());  // parameters do not depend on the fleet
  Rng rng(12);
  const Matrix s4 = RandomMatrix(head + 4 * p + tail, batch, rng);
  Matrix s2(head + 2 * p + tail, batch);
  s2.topRows(head) = s4.topRows(head);
  s2.middleRows(head, p) = s4.middleRows(head + 1 * p, p);      // slot 1
  s2.middleRows(head + p, p) = s4.middleRows(head + 3 * p, p);  // slot 3
  s2.bottomRows(tail) = s4.bottomRows(tail);
  const Matrix w4 = four.ComputeWeights(s4);
  const Matrix w2 = two.ComputeWeights(s2);
  EXPECT_EQ(Matrix(w2.row(0)), Matrix(w4.row(1)));
  EXPECT_EQ(Matrix(w2.row(1)), Matrix(w4.row(3)));
  Matrix swapped = s4;
  swapped.middleRows(head, p) = s4.middleRows(head + 2 * p, p);
  swapped.middleRows(head + 2 * p, p) = s4.middleRows(head, p);
  const Matrix ws = four.ComputeWeights(swapped);
  EXPECT_EQ(Matrix(ws.row(0)), Matrix(w4.row(2)));
  EXPECT_EQ(Matrix(ws.row(2)), Matrix(w4.row(0)));
  EXPECT_EQ(Matrix(ws.row(1)), Matrix(w4.row(1)));
  // Q_tot = Σ_i w_i q_i with these weights, w ≥ 0.
  const Matrix qs = RandomMatrix(4, batch, rng, 2.0f);
  const Matrix qtot = four.Forward(qs, s4);
  EXPECT_TRUE(qtot.isApprox((w4.array() * qs.array()).colwise().sum().matrix(), 1e-6f));
  EXPECT_GE(w4.minCoeff(), 0.0f);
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
