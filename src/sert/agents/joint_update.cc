// The QMIX / VDN joint loss (see joint_update.h).
#include "sert/agents/joint_update.h"

namespace sert::agents {

JointUpdate::JointUpdate(Algo algo, nn::TdLoss loss, const LearnerConfig& cfg, int uavs,
                         int state_size, int batch, uint64_t seed)
    : algo_(algo),
      loss_(loss),
      uavs_(uavs),
      batch_(batch),
      state_(cfg.State()),
      mixer_(MakeMixerBundle(algo, cfg, uavs, state_size, batch, seed)) {
  s_.resize(state_size, batch);
  su_.resize(state_size, batch);
  qs_.resize(uavs, batch);
  tq_.resize(uavs, batch);
}

void JointUpdate::SoftUpdateTarget(float tau) {
  if (mixer_.has_params()) nn::SoftUpdate(*mixer_.store, *mixer_.target_store, tau);
}

double JointUpdate::Update(const replay::TransitionStore& store, std::span<const Sample> joint,
                           const JointValues& values, long long step) {
  for (int j = 0; j < uavs_; ++j) {
    for (int c = 0; c < batch_; ++c) {
      qs_(j, c) = values.q[static_cast<size_t>(j)][static_cast<size_t>(c)];
      tq_(j, c) = values.tmax[static_cast<size_t>(j)][static_cast<size_t>(c)];
    }
  }
  for (int c = 0; c < batch_; ++c)
    store.EncodeGlobal(values.union_groups[static_cast<size_t>(c)], su_.col(c).data(), state_);
  const auto qtot_t = mixer_.target->Forward(tq_, su_.leftCols(batch_));
  target_.resize(static_cast<size_t>(batch_));
  for (int c = 0; c < batch_; ++c) {
    const Sample& s = joint[static_cast<size_t>(c)];
    const float done = s.nstep.done ? 1.0f : 0.0f;
    target_[static_cast<size_t>(c)] = s.nstep.ret + s.nstep.discount * (1 - done) * qtot_t(0, c);
  }
  for (int c = 0; c < batch_; ++c)
    store.EncodeGlobal(joint[static_cast<size_t>(c)].id.group, s_.col(c).data(), state_);
  const auto qtot = mixer_.online->Forward(qs_, s_.leftCols(batch_));
  pred_.resize(static_cast<size_t>(batch_));
  grad_.resize(static_cast<size_t>(batch_));
  for (int c = 0; c < batch_; ++c) pred_[static_cast<size_t>(c)] = qtot(0, c);
  const double loss = nn::ComputeLoss(loss_, pred_, target_, grad_);
  CheckFinite(loss, algo_ == Algo::kQmix ? "QMIX joint" : "VDN joint", step);
  dqtot_ = Eigen::Map<const nn::Matrix>(grad_.data(), 1, batch_);
  if (mixer_.store->Size() > 0) mixer_.store->ZeroGrad();
  dqs_ = mixer_.online->Backward(dqtot_);
  if (mixer_.adam) mixer_.adam->Step();
  return loss;
}

}  // namespace sert::agents
