// The QMIX and VDN joint loss (Rashid et al. 2018; Sunehag et al. 2018; DESIGN.md §4):
//   y = R + γ^m (1 − d) Mix^t(max_a Q^t(s', a), S'),   Q_tot = Mix(Q(s, a), S),
// trained end to end: the mixer's gradient dQ_tot/dq_j flows back into every agent network
// (joint_values.h). VDN's mixer is the sum.
#pragma once

#include <span>

#include "sert/agents/joint_values.h"
#include "sert/agents/learner_parts.h"
#include "sert/agents/mixer_bundle.h"

namespace sert::agents {

class JointUpdate {
 public:
  // `loss` is learner.loss.
  JointUpdate(Algo algo, nn::TdLoss loss, const LearnerConfig& cfg, int uavs, int state_size,
              int batch, uint64_t seed);

  // The joint TD loss on the joint batch (values from ComputeJointValues with union = the
  // joint batch's bootstrap groups): updates the mixer and fills dqs() [N, B]; returns the
  // loss. Throws NumericError on NaN/Inf.
  double Update(const replay::TransitionStore& store, std::span<const Sample> joint,
                const JointValues& values, long long step);
  const nn::Matrix& dqs() const { return dqs_; }

  MixerBundle& bundle() { return mixer_; }
  const MixerBundle& bundle() const { return mixer_; }
  void SoftUpdateTarget(float tau);

 private:
  Algo algo_;
  nn::TdLoss loss_;
  int uavs_;
  int batch_;
  world::StateSpec state_;
  MixerBundle mixer_;
  nn::Matrix s_, su_, qs_, tq_, dqtot_, dqs_;
  std::vector<float> pred_, target_, grad_;
};

}  // namespace sert::agents
