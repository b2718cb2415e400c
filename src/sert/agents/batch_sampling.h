// The batches of one training step (DESIGN.md §4; paper §4.4, Algorithm 1): each primary
// network's batch from the replay sampler of config [replay] (similarity, shared uniform,
// independent, or prioritized with stored priorities) plus, with demonstrations (DQfD), a
// demo_fraction share of slots drawn from the pinned demonstration prefix; and the joint
// batch of the intermediate / QMIX / VDN losses (uniform over steps, the same share of
// demonstration steps). A shared network's batch is split among the UAVs, each part drawn for
// that UAV (similarity to its current state). Every sample carries its n-step return.
// Random streams: one per UAV (DeriveSeed(seed, 100 + i)) and one for the joint batch (99).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "sert/agents/learner_parts.h"
#include "sert/agents/primary_networks.h"
#include "sert/core/rng.h"
#include "sert/replay/priorities.h"
#include "sert/replay/sampler.h"
#include "sert/world/env.h"

namespace sert::agents {

class BatchSampler final : private replay::TdErrorFn {
 public:
  // `networks`: primary networks (priorities are kept per network).
  BatchSampler(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg, int uavs, int networks,
               int batch, world::ObsKind kind, uint64_t seed);

  // The networks and batch buffers that the similarity TD scoring uses (stable for the
  // learner's life; one task per network touches only its own batch).
  void Attach(PrimaryNetworks& nets, std::vector<NetBatch>& batches);
  // Points the samplers (and priorities) at `store`; rebuilt when the store changes.
  void Bind(const replay::TransitionStore& store);

  // Network k's batch into batches[k].samples. `env` supplies the UAVs' current states
  // (similarity); `demo_only` draws every slot from the demonstrations (pretraining).
  void SamplePrimary(int k, PrimaryNetworks& nets, std::vector<NetBatch>& batches,
                     const world::Env* env, bool demo_only);
  void SampleJoint(std::span<Sample> joint, bool demo_only);

  // After network k's update: the new |δ| of its ring samples (prioritized bookkeeping).
  void AfterUpdate(int k, const NetBatch& b);

  bool keeps_priorities() const { return rchoices_.KeepsPriorities(); }
  int num_priority_sets() const { return static_cast<int>(priorities_.size()); }
  replay::Priorities& priorities(int k) { return *priorities_[static_cast<size_t>(k)]; }
  const replay::Priorities& priorities(int k) const { return *priorities_[static_cast<size_t>(k)]; }
  Rng& uav_rng(int i) { return uav_rng_[static_cast<size_t>(i)]; }
  const Rng& uav_rng(int i) const { return uav_rng_[static_cast<size_t>(i)]; }
  Rng& joint_rng() { return joint_rng_; }
  const Rng& joint_rng() const { return joint_rng_; }
  void set_train_steps(long long steps) { train_steps_ = steps; }

 private:
  void FillNStep(Sample& s) const;
  void AbsTdErrors(int uav, std::span<const replay::TransitionId> ids,
                   std::span<float> out) override;

  LearnerConfig cfg_;
  replay::ReplayConfig rcfg_;
  replay::ReplayChoices rchoices_;  // rcfg_'s
  int uavs_;
  int networks_;
  int batch_;
  world::ObsKind kind_;
  bool cut_off_label_;  // learner.n_step_cut = "off_label"
  std::vector<Rng> uav_rng_;
  Rng joint_rng_;
  const replay::TransitionStore* store_ = nullptr;
  std::vector<std::unique_ptr<replay::Sampler>> samplers_;       // per UAV
  std::vector<std::unique_ptr<replay::Priorities>> priorities_;  // per network
  std::vector<std::vector<float>> current_;                      // per UAV: its current state
  std::vector<int> served_;  // the UAVs a network draws for this step (scratch)
  // The networks and batch buffers of the TD scoring (AbsTdErrors), from Attach.
  PrimaryNetworks* nets_ = nullptr;
  std::vector<NetBatch>* batches_ = nullptr;
  std::vector<double> probability_;
  long long train_steps_ = 0;
};

}  // namespace sert::agents
