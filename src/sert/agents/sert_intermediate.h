// SERT-DQN's intermediate Q-network (paper §4.1.1-4.1.4, DESIGN.md §4): the hypernetwork
// mix Q_int(S, A) = Σ_i w_i(S) Q_i(s_i, a_i), w ≥ 0, trained on the joint batch with the
// n-step target (n_step = 1: the paper's)
//   y_int = R + γ^m (1 − d) Σ_i w_i^t(S') max_a Q_i^t(s'_i, a)
// (the exact joint max, since the weights are non-negative), and the values
// v_int(S') = Σ_i w_i^t(S') max_a Q_i^t(s'_i, a) that the primary targets blend in. By default
// the intermediate loss trains the hypernetwork only; with intermediate_trains_primary its
// gradient dQ_int/dq_i also flows into the primary networks (dqs()).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "sert/agents/joint_values.h"
#include "sert/agents/learner_parts.h"
#include "sert/agents/mixer_bundle.h"
#include "sert/world/observation.h"

namespace sert::agents {

class SertIntermediate {
 public:
  // The union of next states has `column_sets` sets of `batch` columns (one per primary
  // network's batch, then the joint batch's); `loss` is learner.loss.
  SertIntermediate(const LearnerConfig& cfg, nn::TdLoss loss, int uavs, int state_size, int batch,
                   int column_sets, uint64_t seed);

  // v_int for every union column, one task per column set, each with its own copy of the
  // target mixer (a network's buffers serve one task at a time).
  void ComputeVInt(TaskRunner& tasks, const replay::TransitionStore& store,
                   const JointValues& values, std::vector<float>& v_int);
  // One update on the joint batch; returns the loss. With `want_dqs`, dqs() holds
  // dQ_int/dq_j [N, B] afterwards. Throws NumericError on NaN/Inf.
  double Update(const replay::TransitionStore& store, std::span<const Sample> joint,
                const JointValues& values, const std::vector<float>& v_int, long long step,
                bool want_dqs);
  const nn::Matrix& dqs() const { return dqs_; }

  // w(S) >= 0 of a global view the caller built (execution, fault/).
  void ViewWeights(const world::GlobalView& global, std::span<float> w);

  MixerBundle& bundle() { return mixer_; }
  const MixerBundle& bundle() const { return mixer_; }
  void SoftUpdateTarget(float tau);
  // After the target changed outside SoftUpdateTarget (loading): refresh the task copies.
  void SyncCopies();

 private:
  nn::TdLoss loss_;
  int uavs_;
  int state_size_;
  world::StateSpec state_;
  int batch_;
  int sets_;
  MixerBundle mixer_;
  std::vector<std::unique_ptr<nn::ParamStore>> copy_stores_;
  std::vector<std::unique_ptr<nn::SertMixer>> target_copies_;
  nn::Matrix s_;   // [S, B] joint-batch states
  nn::Matrix su_;  // [S, sets·B] union next states
  nn::Matrix qs_;  // [N, B]
  nn::Matrix dqtot_;
  nn::Matrix dqs_;
  nn::Matrix view_s_;  // [S, 1]
  std::vector<float> pred_, target_, grad_;
};

}  // namespace sert::agents
