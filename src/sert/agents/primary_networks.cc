// The primary Q-networks, per UAV or shared (see primary_networks.h).
#include "sert/agents/primary_networks.h"

#include <fmt/format.h>

#include <algorithm>

#include "sert/core/error.h"
#include "sert/core/rng.h"
#include "sert/nn/loss.h"

namespace sert::agents {

nn::MlpOptions MovePriorOptions(const LearnerConfig& cfg) {
  nn::MlpOptions o;
  if (cfg.move_prior == 0) return o;
  const world::ObsSpec spec = cfg.Frame();
  SERT_CHECK(spec.frame == world::ObsFrame::kWindow);  // run_config refuses the others
  o.prior_offset = world::WindowMoveScalarOffset(spec);
  o.prior_weight = static_cast<float>(cfg.move_prior);
  return o;
}

PrimaryNetworks::PrimaryNetworks(const LearnerConfig& cfg, int uavs, int obs_size, int online_max,
                                 int target_max, uint64_t seed, float lr)
    : shared_(cfg.shared_network),
      uav_id_(cfg.shared_network && cfg.uav_id_input),
      double_q_(cfg.double_q),
      safe_moves_(cfg.safe_moves),
      uavs_(uavs),
      obs_size_(obs_size),
      input_size_(obs_size + (uav_id_ ? kSharedNetworkSlots : 0)) {
  if (uav_id_ && uavs > kSharedNetworkSlots) {
    ThrowInput(
        "a shared network (learner.shared_network = true) has {} UAV one-hot slots, so it flies "
        "at most {} UAVs, not fleet.uavs = {}; larger fleets need one network per UAV "
        "(learner.shared_network = false) or a shared network without the index "
        "(learner.uav_id_input = false)",
        kSharedNetworkSlots, kSharedNetworkSlots, uavs);
  }
  std::vector<int> sizes = {input_size_};
  sizes.insert(sizes.end(), cfg.hidden.begin(), cfg.hidden.end());
  sizes.push_back(kActions);
  const int count = shared_ ? 1 : uavs;
  const nn::MlpOptions options = MovePriorOptions(cfg);
  for (int k = 0; k < count; ++k) {
    const std::string name = shared_ ? std::string("shared") : fmt::format("uav{}", k);
    nets_.push_back(std::make_unique<QNetwork>(name, sizes, online_max, target_max,
                                               DeriveSeed(seed, 200 + static_cast<uint64_t>(k)), lr,
                                               static_cast<float>(cfg.grad_clip), options));
  }
}

void PrimaryNetworks::SetMovePrior(const LearnerConfig& cfg) {
  const nn::MlpOptions o = MovePriorOptions(cfg);
  for (auto& net : nets_) {
    net->online.SetOutputPrior(o.prior_offset, o.prior_weight);
    net->target.SetOutputPrior(o.prior_offset, o.prior_weight);
  }
}

std::string PrimaryNetworks::Prefix(int k) const {
  return shared_ ? std::string("shared.") : fmt::format("uav{}.", k);
}

void PrimaryNetworks::EncodeStored(const replay::TransitionStore& store, int64_t group, int uav,
                                   float* col) const {
  store.EncodeLocal(group, uav, col);
  if (!uav_id_) return;
  std::fill(col + obs_size_, col + input_size_, 0.0f);
  col[obs_size_ + uav] = 1.0f;
}

void PrimaryNetworks::EncodeView(const world::LocalView& view, int uav, float* col) const {
  world::EncodeLocal(view, col);
  if (!uav_id_) return;
  std::fill(col + obs_size_, col + input_size_, 0.0f);
  col[obs_size_ + uav] = 1.0f;
}

void PrimaryNetworks::BootstrapValues(int k, NetBatch& b, int cols, std::vector<float>& out) {
  QNetwork& net = *nets_[static_cast<size_t>(k)];
  out.resize(static_cast<size_t>(cols));
  const auto m = b.mask.leftCols(cols);
  const nn::ConstMaskRef mref(m);
  const std::span<float> values(out.data(), out.size());
  if (!double_q_) {
    nn::MaxOverActions(net.target.Forward(b.xn.leftCols(cols)), &mref, values);
    return;
  }
  b.argmax.resize(static_cast<size_t>(cols));
  nn::MaxOverActions(net.online.Forward(b.xn.leftCols(cols)), &mref, values,
                     std::span<int32_t>(b.argmax.data(), b.argmax.size()));
  const auto qt = net.target.Forward(b.xn.leftCols(cols));
  for (int c = 0; c < cols; ++c)
    out[static_cast<size_t>(c)] = qt(b.argmax[static_cast<size_t>(c)], c);
}

void PrimaryNetworks::SoftUpdateTargets(float tau) {
  for (auto& n : nets_) nn::SoftUpdate(*n->online_store, *n->target_store, tau);
}

void PrimaryNetworks::HardSyncTargets() {
  for (auto& n : nets_) nn::HardUpdate(*n->online_store, *n->target_store);
}

}  // namespace sert::agents
