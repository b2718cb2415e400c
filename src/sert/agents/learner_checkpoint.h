// The learner family's two files (DESIGN.md §4, "parameters are saved in the safetensors
// format"): the model — the online primary networks and the mixer, what `sert eval` and
// `train.init_from` read — and a checkpoint's whole training state — the target networks,
// Adam moments, the samplers' RNG states and the replay priorities — so that a resumed run
// continues bit for bit. Each file carries the learner's shape (learner_io.h) and is refused,
// with an InputError naming it, when it belongs to another learner.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sert/agents/batch_sampling.h"
#include "sert/agents/learner_io.h"
#include "sert/agents/mixer_bundle.h"
#include "sert/agents/policy_average.h"
#include "sert/agents/primary_networks.h"

namespace sert::agents {

// `mixer` is null for a learner without one (MADQN); a mixer without parameters (VDN) is
// neither written nor read. `average` (learner.policy_average; null when off): the model holds
// the averaged weights instead of the online ones, under the same names, and a checkpoint
// holds them beside the rest.
void SaveModelFile(const std::string& path, const std::map<std::string, std::string>& metadata,
                   const LearnerShape& shape, const PrimaryNetworks& nets, const MixerBundle* mixer,
                   const PolicyAverage* average);
// Loads the online networks (targets set equal) and the mixer; returns the file's metadata.
// A model of another grid or fleet loads where CheckModelFits (learner_io.h) lets it
// (`size_free_grid`: the observation's size does not depend on the grid): its primary networks
// only, and `*mixer_loaded` says whether the mixer came too.
std::map<std::string, std::string> LoadModelFile(const std::string& path, const LearnerShape& shape,
                                                 PrimaryNetworks& nets, MixerBundle* mixer,
                                                 bool size_free_grid, bool* mixer_loaded);
// A curriculum's start from another run's model: its primary networks (the files must agree on
// shared against per-UAV networks), and its mixer where one is given and the file's is of the
// same algorithm, state and layout and fits (MixerFits, learner_io.h); returns whether the
// mixer loaded.
bool InitFromFile(const std::string& path, const LearnerShape& shape, PrimaryNetworks& nets,
                  MixerBundle* mixer);

// Replay priorities read from a checkpoint, kept until the first training step binds the
// sampler to its store.
struct PendingPriorities {
  std::vector<float> abs_td;
  std::vector<int64_t> counters;
  std::string source;
};

void SaveStateFile(const std::string& path, const LearnerShape& shape, long long train_steps,
                   const PrimaryNetworks& nets, const MixerBundle* mixer,
                   const PolicyAverage* average, const BatchSampler& sampler);
// Restores what SaveStateFile wrote and returns the training step count; with
// `keeps_priorities` the priorities go to `pending` (InputError when they are missing).
long long LoadStateFile(const std::string& path, const LearnerShape& shape, PrimaryNetworks& nets,
                        MixerBundle* mixer, PolicyAverage* average, BatchSampler& sampler,
                        bool keeps_priorities, std::vector<PendingPriorities>& pending);

}  // namespace sert::agents
