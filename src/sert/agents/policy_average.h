// The averaged policy of learner.policy_average (beyond the paper; README "Learning"): an
// exponential moving average of the online networks' weights — every primary network and the
// mixer — updated after every training step, p <- r·online + (1 − r)·p, and saved as the run's
// model in place of the online weights (Polyak averaging, Polyak & Juditsky 1992; for DQN,
// Nikishin et al. 2018, "Improving stability in deep reinforcement learning with weight
// averaging"). The learner keeps acting, and learning, with its online networks; only what
// `sert eval` and a curriculum's `train.init_from` read is the average. With r = tau and a
// soft update every training step the average is the target networks. The copies sit in stores
// of their own, which no network reads.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sert/agents/mixer_bundle.h"
#include "sert/agents/primary_networks.h"
#include "sert/core/safetensors.h"
#include "sert/nn/params.h"

namespace sert::agents {

class PolicyAverage {
 public:
  // Copies of the networks' current weights; `mixer` null or without parameters: none kept.
  PolicyAverage(const PrimaryNetworks& nets, const MixerBundle* mixer);

  // p <- rate·online + (1 − rate)·p for every network.
  void Update(const PrimaryNetworks& nets, const MixerBundle* mixer, float rate);
  // p <- online (the networks were loaded or replaced).
  void Sync(const PrimaryNetworks& nets, const MixerBundle* mixer);

  // Primary network k's average, and the mixer's (null when none is kept).
  const nn::ParamStore& net(int k) const { return *nets_[static_cast<size_t>(k)]; }
  const nn::ParamStore* mixer() const { return mixer_.get(); }

  // The averages as `prefix`-named tensors of a checkpoint ("<net prefix>average." and
  // "mixer.average."), and back; InputError naming `path` when one is missing.
  void Append(const PrimaryNetworks& nets, SafetensorsFile& file) const;
  void Load(const SafetensorsFile& file, const PrimaryNetworks& nets, const std::string& path);

 private:
  std::vector<std::unique_ptr<nn::ParamStore>> nets_;
  std::unique_ptr<nn::ParamStore> mixer_;
};

}  // namespace sert::agents
