// SERT-DQN's intermediate Q-network (see sert_intermediate.h).
#include "sert/agents/sert_intermediate.h"

#include "sert/core/error.h"

namespace sert::agents {

using replay::TransitionStore;

SertIntermediate::SertIntermediate(const LearnerConfig& cfg, nn::TdLoss loss, int uavs,
                                   int state_size, int batch, int column_sets, uint64_t seed)
    : loss_(loss),
      uavs_(uavs),
      state_size_(state_size),
      state_(cfg.State()),
      batch_(batch),
      sets_(column_sets),
      mixer_(MakeMixerBundle(Algo::kSert, cfg, uavs, state_size, column_sets * batch, seed)) {
  const nn::SertMixerOptions o = SertOptions(cfg);
  for (int k = 0; k < sets_; ++k) {
    copy_stores_.push_back(std::make_unique<nn::ParamStore>());
    target_copies_.push_back(std::make_unique<nn::SertMixer>(*copy_stores_.back(), "mixer", uavs,
                                                             state_size, batch, seed, o));
  }
  SyncCopies();
  s_.resize(state_size, batch);
  su_.resize(state_size, column_sets * batch);
  qs_.resize(uavs, batch);
}

void SertIntermediate::SyncCopies() {
  for (auto& c : copy_stores_) nn::HardUpdate(*mixer_.target_store, *c);
}

void SertIntermediate::SoftUpdateTarget(float tau) {
  nn::SoftUpdate(*mixer_.store, *mixer_.target_store, tau);
  SyncCopies();
}

void SertIntermediate::ComputeVInt(TaskRunner& tasks, const TransitionStore& store,
                                   const JointValues& values, std::vector<float>& v_int) {
  SERT_CHECK(values.union_count == sets_ * batch_);
  v_int.resize(static_cast<size_t>(values.union_count));
  tasks.Run(sets_, [&](int set) {
    const int offset = set * batch_;
    for (int c = 0; c < batch_; ++c) {
      store.EncodeGlobal(values.union_groups[static_cast<size_t>(offset + c)],
                         su_.col(offset + c).data(), state_);
    }
    const auto w =
        target_copies_[static_cast<size_t>(set)]->ComputeWeights(su_.middleCols(offset, batch_));
    for (int c = 0; c < batch_; ++c) {
      float v = 0;
      for (int j = 0; j < uavs_; ++j)
        v += w(j, c) * values.tmax[static_cast<size_t>(j)][static_cast<size_t>(offset + c)];
      v_int[static_cast<size_t>(offset + c)] = v;
    }
  });
}

double SertIntermediate::Update(const TransitionStore& store, std::span<const Sample> joint,
                                const JointValues& values, const std::vector<float>& v_int,
                                long long step, bool want_dqs) {
  const int offset = values.union_count - batch_;
  for (int c = 0; c < batch_; ++c)
    store.EncodeGlobal(joint[static_cast<size_t>(c)].id.group, s_.col(c).data(), state_);
  for (int j = 0; j < uavs_; ++j) {
    for (int c = 0; c < batch_; ++c)
      qs_(j, c) = values.q[static_cast<size_t>(j)][static_cast<size_t>(c)];
  }
  const auto qint = mixer_.online->Forward(qs_, s_.leftCols(batch_));
  pred_.resize(static_cast<size_t>(batch_));
  target_.resize(static_cast<size_t>(batch_));
  grad_.resize(static_cast<size_t>(batch_));
  for (int c = 0; c < batch_; ++c) {
    const Sample& s = joint[static_cast<size_t>(c)];
    const float done = s.nstep.done ? 1.0f : 0.0f;
    target_[static_cast<size_t>(c)] =
        s.nstep.ret + s.nstep.discount * (1 - done) * v_int[static_cast<size_t>(offset + c)];
    pred_[static_cast<size_t>(c)] = qint(0, c);
  }
  const double loss = nn::ComputeLoss(loss_, pred_, target_, grad_);
  CheckFinite(loss, "intermediate network", step);
  dqtot_ = Eigen::Map<const nn::Matrix>(grad_.data(), 1, batch_);
  mixer_.store->ZeroGrad();
  const auto dqs = mixer_.online->Backward(dqtot_);
  mixer_.adam->Step();
  if (want_dqs) dqs_ = dqs;
  return loss;
}

void SertIntermediate::ViewWeights(const world::GlobalView& global, std::span<float> w) {
  SERT_CHECK(global.uavs == uavs_ && static_cast<int>(w.size()) >= uavs_);
  if (view_s_.rows() != state_size_) view_s_.resize(state_size_, 1);  // once
  world::EncodeGlobal(global, view_s_.data(), state_);
  const auto wts = static_cast<nn::SertMixer&>(*mixer_.online).ComputeWeights(view_s_);
  for (int i = 0; i < uavs_; ++i) w[static_cast<size_t>(i)] = wts(i, 0);
}

}  // namespace sert::agents
