// A mixer with its target copy and optimiser (DESIGN.md §4): the SERT hypernetwork
// (intermediate Q-network, paper §4.1.1, Adam with lr 3e-4 on its hidden layers and 8e-4 on
// its output layer), QMIX's mixer or VDN's sum (no parameters, no optimiser), through
// nn::MakeMixer-style construction from the learner config. Saved as "mixer.*" tensors.
#pragma once

#include <memory>

#include "sert/agents/learner_config.h"
#include "sert/agents/learner_parts.h"
#include "sert/nn/adam.h"
#include "sert/nn/mixers.h"
#include "sert/nn/params.h"

namespace sert::agents {

struct MixerBundle {
  std::unique_ptr<nn::ParamStore> store = std::make_unique<nn::ParamStore>();
  std::unique_ptr<nn::ParamStore> target_store = std::make_unique<nn::ParamStore>();
  std::unique_ptr<nn::Mixer> online;
  std::unique_ptr<nn::Mixer> target;
  std::unique_ptr<nn::Adam> adam;  // null for VDN (no parameters)
  bool has_params() const { return online && store->Size() > 0; }
};

// The SERT hypernetwork's options of `cfg`: its width, and per-UAV weights over the summary's
// slots with learner.mixer_per_uav.
nn::SertMixerOptions SertOptions(const LearnerConfig& cfg);

// The mixer of `algo` (not MADQN) for `uavs` agents and global states of `state_size`,
// batches up to `max_batch` columns; initial weights from `seed`; target = online.
MixerBundle MakeMixerBundle(Algo algo, const LearnerConfig& cfg, int uavs, int state_size,
                            int max_batch, uint64_t seed);

}  // namespace sert::agents
