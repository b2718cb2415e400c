// The learner family of DESIGN.md §4 (paper §4.1-4.4, §5.2, §5.6): per-UAV primary
// Q-networks `in -> 128 -> 64 -> 4` with targets, plus, by algorithm:
//   sert-dqn  the intermediate Q-network Q_int(S, A) = Σ_i w_i(S) Q_i(s_i, a_i) (SertMixer,
//             trained on y_int = R + γ(1-d) Σ_i w_i^t(S') max_a Q_i^t(s'_i, a)) and the
//             λ-blended primary target
//               y_i = r_i + γ(1-d) [λ max_A Q_int^t(S', A) + (1-λ) max_a Q_i^t(s'_i, a)];
//             primary batches come from the similarity / shared / independent sampler;
//   madqn     independent DQNs on the local-only observation, each on its own replay;
//   qmix/vdn  the joint TD loss on Q_tot through the QMIX mixer / the sum, end to end.
// One training step runs in phases whose tasks touch disjoint networks, so the UAVs'
// updates run in parallel with results identical to one thread:
//   a. sample every batch (each UAV with its own RNG stream; similarity TD errors use only
//      that UAV's networks);
//   b. target values of every next state the batches need, one task per UAV network, then
//      the target mixer;
//   c. the primary updates (one task per UAV) beside the mixer update;
//   d. the soft target update every target_update_interval steps.
#pragma once

#include "sert/agents/learner.h"

namespace sert::agents {

std::unique_ptr<Learner> MakeMultiAgentDqn(const LearnerConfig& cfg,
                                           const replay::ReplayConfig& rcfg,
                                           const world::World& world, uint64_t seed, int threads);

}  // namespace sert::agents
