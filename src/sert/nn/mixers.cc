// SERT, QMIX and VDN mixers (see mixers.h).
#include "sert/nn/mixers.h"

#include <utility>

#include "sert/core/error.h"

namespace sert::nn {
namespace {

void CheckInputs(const ConstMatrixRef& qs, const ConstMatrixRef& state, int n, int s,
                 Eigen::Index max_batch) {
  SERT_CHECK(qs.rows() == n && state.rows() == s && qs.cols() == state.cols());
  SERT_CHECK(qs.cols() >= 1 && qs.cols() <= max_batch);
}

// The SERT hypernetwork's input: the whole state, or with per-UAV weights the state less the
// other N − 1 slots.
int HyperInput(int num_agents, int state_size, const SertMixerOptions& o) {
  if (o.per_agent_width == 0) return state_size;
  SERT_CHECK(o.per_agent_width > 0 && o.per_agent_offset >= 0 &&
             o.per_agent_offset + num_agents * o.per_agent_width <= state_size);
  return state_size - (num_agents - 1) * o.per_agent_width;
}

}  // namespace

// ---------------------------------------------------------------------------------- SERT

SertMixer::SertMixer(ParamStore& store, const std::string& name, int num_agents, int state_size,
                     int max_batch, uint64_t seed, SertMixerOptions options)
    : num_agents_(num_agents),
      state_size_(state_size),
      per_offset_(options.per_agent_offset),
      per_width_(options.per_agent_width),
      hyper_(store, name + ".hyper",
             {HyperInput(num_agents, state_size, options), options.hidden, options.hidden,
              options.per_agent_width > 0 ? 1 : num_agents},
             options.per_agent_width > 0 ? num_agents * max_batch : max_batch, seed,
             MlpOptions{.hidden = Activation::kRelu,
                        .output = Activation::kRelu,
                        .sparse_input = options.sparse_input}),
      hidden_group_(name + ".hidden"),
      output_group_(name + ".output"),
      qs_(Matrix::Zero(num_agents, max_batch)),
      qtot_(Matrix::Zero(1, max_batch)),
      dw_(Matrix::Zero(num_agents, max_batch)),
      dqs_(Matrix::Zero(num_agents, max_batch)) {
  SERT_CHECK(num_agents > 0 && state_size > 0);
  if (PerAgent()) x_ = Matrix::Zero(hyper_.InputSize(), Eigen::Index{num_agents} * max_batch);
  const size_t output_begin = hyper_.Layer(hyper_.NumLayers() - 1).ParamBegin();
  store.AddGroup(hidden_group_, hyper_.ParamBegin(), output_begin);
  store.AddGroup(output_group_, output_begin, hyper_.ParamEnd());
}

std::map<std::string, float> SertMixer::GroupLearningRates(float hidden_lr, float output_lr) const {
  return {{hidden_group_, hidden_lr}, {output_group_, output_lr}};
}

ConstMatrixMap SertMixer::ComputeWeights(const ConstMatrixRef& state) {
  if (!PerAgent()) return hyper_.Forward(state);
  SERT_CHECK(state.rows() == state_size_ && state.cols() * num_agents_ <= x_.cols());
  const Eigen::Index n = num_agents_, head = per_offset_, p = per_width_;
  const Eigen::Index tail = state_size_ - head - n * p;
  for (Eigen::Index b = 0; b < state.cols(); ++b) {
    for (Eigen::Index i = 0; i < n; ++i) {
      auto x = x_.col(b * n + i);
      x.head(head) = state.col(b).head(head);
      x.segment(head, p) = state.col(b).segment(head + i * p, p);
      x.tail(tail) = state.col(b).tail(tail);
    }
  }
  hyper_.Forward(x_.leftCols(state.cols() * n));
  return Weights();
}

ConstMatrixMap SertMixer::Weights() const {
  const ConstMatrixMap out = hyper_.Output();
  if (!PerAgent()) return out;
  // The [1, N·B] output, column b·N + i, read as [N, B] (column-major: the same memory).
  return {out.data(), num_agents_, out.cols() / num_agents_};
}

ConstMatrixMap SertMixer::Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) {
  CheckInputs(qs, state, num_agents_, StateSize(), qs_.cols());
  const Eigen::Index batch = qs.cols();
  qs_.leftCols(batch) = qs;
  const ConstMatrixMap w = ComputeWeights(state);  // [N, B]
  qtot_.leftCols(batch) = (w.array() * qs.array()).colwise().sum();
  return {qtot_.data(), 1, batch};
}

ConstMatrixMap SertMixer::Backward(const ConstMatrixRef& d_qtot) {
  const ConstMatrixMap w = Weights();
  const Eigen::Index batch = w.cols();
  SERT_CHECK(d_qtot.rows() == 1 && d_qtot.cols() == batch);
  // ∂Q_tot/∂q_i = w_i and ∂Q_tot/∂w_i = q_i.
  dqs_.leftCols(batch) = w.array().rowwise() * d_qtot.row(0).array();
  dw_.leftCols(batch) = qs_.leftCols(batch).array().rowwise() * d_qtot.row(0).array();
  if (PerAgent()) {
    // dw [N, B] is the gradient of the [1, N·B] output in the same memory order.
    hyper_.Backward(ConstMatrixMap(dw_.data(), 1, batch * num_agents_), /*want_input_grad=*/false);
  } else {
    hyper_.Backward(dw_.leftCols(batch), /*want_input_grad=*/false);
  }
  return {dqs_.data(), num_agents_, batch};
}

// ---------------------------------------------------------------------------------- QMIX

QmixMixer::QmixMixer(ParamStore& store, const std::string& name, int num_agents, int state_size,
                     int max_batch, uint64_t seed, int embed)
    : num_agents_(num_agents),
      state_size_(state_size),
      embed_(embed),
      init_rng_(seed),
      hyper_w1_(store, name + ".hyper_w_1", state_size, num_agents * embed, Activation::kIdentity,
                max_batch, init_rng_),
      hyper_b1_(store, name + ".hyper_b_1", state_size, embed, Activation::kIdentity, max_batch,
                init_rng_),
      hyper_wf_(store, name + ".hyper_w_final", state_size, embed, Activation::kIdentity, max_batch,
                init_rng_),
      v_hidden_(store, name + ".V.0", state_size, embed, Activation::kRelu, max_batch, init_rng_),
      v_out_(store, name + ".V.2", embed, 1, Activation::kIdentity, max_batch, init_rng_),
      qs_(Matrix::Zero(num_agents, max_batch)),
      w1_(Matrix::Zero(Eigen::Index{num_agents} * embed, max_batch)),
      w_final_(Matrix::Zero(embed, max_batch)),
      hidden_(Matrix::Zero(embed, max_batch)),
      qtot_(Matrix::Zero(1, max_batch)),
      d_hidden_(Matrix::Zero(embed, max_batch)),
      d_w1_(Matrix::Zero(Eigen::Index{num_agents} * embed, max_batch)),
      d_wf_(Matrix::Zero(embed, max_batch)),
      dqs_(Matrix::Zero(num_agents, max_batch)) {
  SERT_CHECK(num_agents > 0 && state_size > 0 && embed > 0);
}

ConstMatrixMap QmixMixer::Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) {
  CheckInputs(qs, state, num_agents_, state_size_, qs_.cols());
  batch_ = static_cast<int>(qs.cols());
  const Eigen::Index b = batch_;
  const Eigen::Index e = embed_;
  qs_.leftCols(b) = qs;
  w1_.leftCols(b) = hyper_w1_.Forward(state).cwiseAbs();       // [N·E, B]
  w_final_.leftCols(b) = hyper_wf_.Forward(state).cwiseAbs();  // [E, B]
  auto hidden = hidden_.leftCols(b);                           // [E, B]
  hidden = hyper_b1_.Forward(state);
  // h(e, b) = b1(e, b) + Σ_i qs(i, b)·w1(i·E + e, b): the per-sample bmm of qs [1, N] by
  // w1 [N, E], done as N broadcast rows.
  for (int i = 0; i < num_agents_; ++i) {
    hidden.array() += w1_.block(i * e, 0, e, b).array().rowwise() * qs.row(i).array();
  }
  ApplyActivation(Activation::kElu, hidden);
  const ConstMatrixMap v = v_out_.Forward(v_hidden_.Forward(state));  // [1, B]
  qtot_.leftCols(b) = (hidden.array() * w_final_.leftCols(b).array()).colwise().sum() + v.array();
  return {qtot_.data(), 1, b};
}

ConstMatrixMap QmixMixer::Backward(const ConstMatrixRef& d_qtot) {
  const Eigen::Index b = batch_;
  const Eigen::Index e = embed_;
  SERT_CHECK(b > 0 && d_qtot.rows() == 1 && d_qtot.cols() == b);
  const auto g = d_qtot.row(0).array();  // [1, B]

  v_out_.Backward(d_qtot, /*want_input_grad=*/true);
  v_hidden_.Backward(v_out_.InputGrad(), /*want_input_grad=*/false);

  // Q_tot = Σ_e h(e)·|f(e)|: ∂/∂f = g·h·sign(f) (PyTorch's abs backward: 0 at 0).
  auto d_wf = d_wf_.leftCols(b);
  d_wf = (hidden_.leftCols(b).array().rowwise() * g) * hyper_wf_.Output().array().sign();
  hyper_wf_.Backward(d_wf, /*want_input_grad=*/false);

  // ∂/∂h = g·w_final, then through the ELU (its derivative from its output).
  auto d_pre = d_hidden_.leftCols(b);
  d_pre = w_final_.leftCols(b).array().rowwise() * g;
  ActivationBackward(Activation::kElu, hidden_.leftCols(b), d_pre, d_pre);
  hyper_b1_.Backward(d_pre, /*want_input_grad=*/false);

  auto d_w1 = d_w1_.leftCols(b);
  auto dqs = dqs_.leftCols(b);
  for (int i = 0; i < num_agents_; ++i) {
    const auto w1_i = w1_.block(i * e, 0, e, b).array();
    d_w1.middleRows(i * e, e).array() = d_pre.array().rowwise() * qs_.row(i).head(b).array();
    dqs.row(i) = (d_pre.array() * w1_i).colwise().sum();
  }
  d_w1.array() *= hyper_w1_.Output().array().sign();
  hyper_w1_.Backward(d_w1, /*want_input_grad=*/false);
  return {dqs_.data(), num_agents_, b};
}

// ---------------------------------------------------------------------------------- VDN

VdnMixer::VdnMixer(int num_agents, int state_size, int max_batch)
    : num_agents_(num_agents),
      state_size_(state_size),
      qtot_(Matrix::Zero(1, max_batch)),
      dqs_(Matrix::Zero(num_agents, max_batch)) {
  SERT_CHECK(num_agents > 0 && state_size >= 0 && max_batch > 0);
}

ConstMatrixMap VdnMixer::Forward(const ConstMatrixRef& qs, const ConstMatrixRef& state) {
  CheckInputs(qs, state, num_agents_, state_size_, qtot_.cols());
  batch_ = static_cast<int>(qs.cols());
  qtot_.leftCols(batch_) = qs.colwise().sum();
  return {qtot_.data(), 1, batch_};
}

ConstMatrixMap VdnMixer::Backward(const ConstMatrixRef& d_qtot) {
  SERT_CHECK(batch_ > 0 && d_qtot.rows() == 1 && d_qtot.cols() == batch_);
  dqs_.leftCols(batch_).rowwise() = d_qtot.row(0);
  return {dqs_.data(), num_agents_, batch_};
}

std::unique_ptr<Mixer> MakeMixer(MixerKind kind, ParamStore& store, const std::string& name,
                                 int num_agents, int state_size, int max_batch, uint64_t seed) {
  switch (kind) {
    case MixerKind::kSert:
      return std::make_unique<SertMixer>(store, name, num_agents, state_size, max_batch, seed);
    case MixerKind::kQmix:
      return std::make_unique<QmixMixer>(store, name, num_agents, state_size, max_batch, seed);
    case MixerKind::kVdn:
      return std::make_unique<VdnMixer>(num_agents, state_size, max_batch);
  }
  SERT_CHECK(false);
  return nullptr;
}

}  // namespace sert::nn
