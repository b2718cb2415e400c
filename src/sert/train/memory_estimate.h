// An up-front estimate of the memory a training (or an evaluation) will take, so that a
// config whose sizes are each inside their declared range but together do not fit
// (learner.hidden = [65536, 65536], replay.capacity = 1e9, learner.batch_size = 65536 on a
// 15 x 15 grid) is refused before anything is built, as an InputError naming the keys and
// the figures (exit code 2), instead of std::bad_alloc or the kernel's OOM killer midway.
//
// The estimate counts the large buffers: per UAV the network's parameters (online, target,
// gradients, Adam's two moments, a staging copy) and its batch activations; the mixer's
// hypernetwork and its per-column activations over the union batch; and the replay store
// (replay::TransitionStore::BytesPerTransition per UAV-transition). It is compared with the
// machine's memory (MemTotal + SwapTotal of /proc/meminfo): what cannot fit there can never run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sert/train/run_config.h"
#include "sert/world/world.h"

namespace sert::train {

struct MemoryEstimate {
  double networks_bytes = 0;     // parameters and optimiser state, every UAV and the mixer
  double activations_bytes = 0;  // batch buffers of one training step
  double replay_bytes = 0;       // the transition store (0 when not counted)
  double total() const { return networks_bytes + activations_bytes + replay_bytes; }
};

// Without `with_mixer` (a learner built for acting on another size, agents::LearnerUse::kAct)
// the mixer is not counted.
MemoryEstimate EstimateMemory(const RunConfig& cfg, const world::World& world, bool with_replay,
                              bool with_mixer = true);

// MemTotal + SwapTotal in bytes (0 when unknown: then nothing is refused).
double MachineMemoryBytes();

// InputError when the estimate exceeds `limit_bytes` (default: MachineMemoryBytes()).
void CheckMemoryFits(const RunConfig& cfg, const world::World& world, bool with_replay,
                     double limit_bytes = -1, bool with_mixer = true);

}  // namespace sert::train
