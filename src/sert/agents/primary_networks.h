// The primary Q-networks of DESIGN.md §4 (paper §4.1.3, Table 1): MLP in → 128 → 64 → 4 with
// a target network and Adam, one per UAV — or, with learner.shared_network, one network for
// every UAV (PyMARL's default; Terry et al., "Revisiting parameter sharing in multi-agent
// deep RL"), trained on every UAV's transitions. A shared network's input is the observation
// followed by the UAV's index one-hot over kSharedNetworkSlots slots, so the same network
// serves any fleet up to that size; with learner.uav_id_input = false the observation alone, so
// it serves any fleet. With learner.move_prior = β (the window frame) every Q-value of move a
// is the network's output plus β times the observation's scalar for a toward the nearest cell
// left (+1 nearer, 0, −1 farther): the network learns what to add to that direction, and where
// it has learned nothing the direction decides (our addition). The encoders write a network's input
// columns from the replay store or from a view the caller built; the bootstrap values serve every
// target of the family.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sert/agents/learner_config.h"
#include "sert/agents/learner_parts.h"
#include "sert/agents/q_network.h"
#include "sert/world/observation.h"

namespace sert::agents {

// The slots of a shared network's UAV one-hot: the largest fleet one shared network flies (its
// input size, fixed in every saved model).
inline constexpr int kSharedNetworkSlots = 8;

// The primary networks' MLP options: learner.move_prior's output prior, or none.
nn::MlpOptions MovePriorOptions(const LearnerConfig& cfg);

class PrimaryNetworks {
 public:
  // `obs_size` is the observation's length; `online_max` / `target_max` bound the columns of
  // one forward pass of the online / target networks.
  PrimaryNetworks(const LearnerConfig& cfg, int uavs, int obs_size, int online_max, int target_max,
                  uint64_t seed, float lr);

  int count() const { return static_cast<int>(nets_.size()); }  // N, or 1 when shared
  bool shared() const { return shared_; }
  int NetOf(int uav) const { return shared_ ? 0 : uav; }
  int uavs() const { return uavs_; }
  int obs_size() const { return obs_size_; }
  int input_size() const { return input_size_; }
  // The UAVs whose views network k evaluates in the joint parts (k alone, or all).
  int FirstServed(int k) const { return shared_ ? 0 : k; }
  int NumServed() const { return shared_ ? uavs_ : 1; }
  QNetwork& net(int k) { return *nets_[static_cast<size_t>(k)]; }
  const QNetwork& net(int k) const { return *nets_[static_cast<size_t>(k)]; }
  // Tensor-name prefix of network k in model files: "uav{k}." or "shared.".
  std::string Prefix(int k) const;

  // Network input of UAV `uav` at `group` of `store` / of `view`, into `col`.
  void EncodeStored(const replay::TransitionStore& store, int64_t group, int uav, float* col) const;
  void EncodeView(const world::LocalView& view, int uav, float* col) const;

  // The bootstrap values of network k on xn[:, :cols] (legal moves in mask): max_a Q^t(s', a),
  // or with double_q Q^t(s', argmax_a Q(s', a)). Uses the online network's buffers, so call
  // it before the online forward pass that a backward pass needs.
  void BootstrapValues(int k, NetBatch& b, int cols, std::vector<float>& out);

  // The moves a network chooses among in a stored state: the legal ones, or with
  // learner.safe_moves those the UAV did not know to be blocked.
  uint8_t Mask(const replay::TransitionStore& store, int64_t group, int uav) const {
    return safe_moves_ ? store.SafeMask(group, uav) : store.LegalMask(group, uav);
  }

  void SoftUpdateTargets(float tau);
  void HardSyncTargets();
  // Gives every network (online and target) the move prior of `cfg` (MovePriorOptions).
  void SetMovePrior(const LearnerConfig& cfg);

 private:
  bool shared_;
  bool uav_id_;  // the input ends with the UAV's index one-hot
  bool double_q_;
  bool safe_moves_;
  int uavs_;
  int obs_size_;
  int input_size_;
  std::vector<std::unique_ptr<QNetwork>> nets_;
};

}  // namespace sert::agents
