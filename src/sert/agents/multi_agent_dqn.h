// The learner family of DESIGN.md §4 (paper §4.1-4.4, §5.2, §5.6) and how one training step
// runs. Primary Q-networks per UAV or one shared (primary_networks.h), plus, by algorithm:
//   sert-dqn  the intermediate Q-network Q_int(S, A) = Σ_i w_i(S) Q_i(s_i, a_i)
//             (sert_intermediate.h) and the λ-blended primary target (primary_update.h);
//             primary batches from the similarity / shared / independent / prioritized
//             sampler (batch_sampling.h);
//   madqn     independent DQNs on the local-only observation, each on its own replay;
//   qmix/vdn  the joint TD loss on Q_tot through the QMIX mixer / the sum, end to end
//             (joint_update.h).
// One training step runs in phases whose tasks touch disjoint networks, so the networks'
// updates run in parallel with results identical to one thread:
//   a. sample every batch (each UAV with its own RNG stream; similarity TD errors use only
//      that UAV's network) with each sample's n-step return;
//   b. the values the joint parts need, one task per primary network (joint_values.h), then
//      SERT's v_int through copies of the target mixer;
//   c. the primary updates (one task per network) beside the mixer update;
//   d. the soft target update every target_update_interval steps.
// The class below is the family: what the algorithms share is multi_agent_dqn.cc (building,
// acting, persistence, the phases every step shares); each algorithm's step is a file of its
// own: sert_dqn_step.cc, madqn_step.cc and qmix_vdn_step.cc. Internal to agents/ (the rest of
// the code builds a learner with MakeLearner, learner.h).
#pragma once

#include <array>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sert/agents/batch_sampling.h"
#include "sert/agents/joint_update.h"
#include "sert/agents/joint_values.h"
#include "sert/agents/learner.h"
#include "sert/agents/learner_checkpoint.h"
#include "sert/agents/learner_parts.h"
#include "sert/agents/margin_loss.h"
#include "sert/agents/mixer_bundle.h"
#include "sert/agents/policy_average.h"
#include "sert/agents/primary_networks.h"
#include "sert/agents/primary_update.h"
#include "sert/agents/sert_intermediate.h"

namespace sert::agents {

class MultiAgentDqn final : public Learner {
 public:
  MultiAgentDqn(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                const world::World& world, uint64_t seed, int threads,
                LearnerUse use = LearnerUse::kTrain);

  const LearnerConfig& config() const override { return cfg_; }
  world::ObsKind obs_kind() const override {
    return choices_.algo == Algo::kMadqn ? world::ObsKind::kLocalOnly : world::ObsKind::kLocal;
  }
  int num_uavs() const override { return n_; }
  long long train_steps() const override { return train_steps_; }
  PhaseTimes phase_times() const override { return times_; }

  void QValues(const Env& env, int uav, std::array<float, 4>& q) override;
  // ---- execution on caller-built views (fault/: SERT-DQN+, the policy bank) ----
  bool ViewValues(std::span<const int> nets, std::span<const world::LocalView> views,
                  const world::GlobalView* global, std::span<std::array<float, 4>> q,
                  std::span<float> w) override;
  Move Act(const Env& env, int uav, double epsilon, Rng& rng) override;

  TrainStats TrainStep(const replay::TransitionStore& store, const Env& env) override;
  TrainStats PretrainStep(const replay::TransitionStore& store) override;
  void InitFrom(const std::string& path) override;

  // ---- persistence (learner_checkpoint.h) ----
  void SaveModel(const std::string& path,
                 const std::map<std::string, std::string>& metadata) const override;
  std::map<std::string, std::string> LoadModel(const std::string& path) override;
  bool MixerTrained() const override { return mixer_trained_; }
  void SetMovePrior(double beta) override;
  void SaveState(const std::string& path) const override;
  void LoadState(const std::string& path) override;

 private:
  using Clock = std::chrono::steady_clock;
  static double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
  }

  // MADQN learns from each UAV's own replay only, whatever the config's sampler says.
  static replay::ReplayConfig EffectiveReplay(Algo algo, replay::ReplayConfig r);
  static int TargetMax(const LearnerConfig& cfg, int uavs, int union_cols);
  static int OnlineMax(const LearnerConfig& cfg, int uavs, int union_cols);
  LearnerShape Shape() const {
    const world::StateSpec state = cfg_.State();
    return {cfg_.algo,
            n_,
            rows_,
            cols_,
            cfg_.shared_network,
            cfg_.uav_id_input,
            state.kind == world::StateKind::kSummary ? state.blocks : 0,
            cfg_.mixer_per_uav,
            cfg_.Frame().Idle(),
            cfg_.move_prior};
  }
  const MixerBundle* Mixer() const;
  MixerBundle* Mixer();
  const PolicyAverage* Average() const { return average_ ? &*average_ : nullptr; }
  PolicyAverage* Average() { return average_ ? &*average_ : nullptr; }

  // One training step on the bound store: the algorithm's step, then the target update.
  TrainStats Step(const replay::TransitionStore& store, const Env* env, bool demo_only);
  void UpdateTargets();
  // What every primary network's target needs: λ, the v_int slice of network k, the margin.
  PrimaryTargets Targets(int k, double lambda) const;
  void Primary(int k, double lambda, long long step);
  void SampleTask(int k, bool demo_only);
  // Phase a: the primary batches (and the joint batch).
  void RunSampling(bool demo_only, bool with_joint);
  // The step's losses from the primary batches (their mean), after each network's update.
  TrainStats Collect(double intermediate_loss);

  // The algorithms' steps, one file each.
  TrainStats SertStep(long long step, bool demo_only);   // sert_dqn_step.cc
  TrainStats MadqnStep(long long step, bool demo_only);  // madqn_step.cc
  TrainStats JointStep(long long step, bool demo_only);  // qmix_vdn_step.cc

  LearnerConfig cfg_;
  LearnerChoices choices_;  // cfg_'s, parsed once
  replay::ReplayConfig rcfg_;
  replay::ReplayChoices rchoices_;  // rcfg_'s
  world::ObsSpec frame_;            // of the local observations
  bool mixer_trained_ = true;       // false after LoadModel of another grid or fleet
  int n_;
  int rows_;
  int cols_;
  int state_size_;
  int batch_;
  int union_cols_;
  TaskRunner tasks_;
  nn::TdLoss loss_;
  PrimaryNetworks nets_;
  BatchSampler sampler_;
  std::vector<NetBatch> batches_;     // per primary network
  std::vector<Sample> joint_;         // [B] the joint batch
  std::vector<JointMargin> margins_;  // per primary network (QMIX/VDN with demonstrations)
  JointValues values_;
  std::vector<float> v_int_;  // per union column (SERT-DQN)
  std::optional<SertIntermediate> sert_;
  std::optional<JointUpdate> joint_update_;
  std::optional<PolicyAverage> average_;  // learner.policy_average > 0
  std::vector<PendingPriorities> pending_priorities_;
  const replay::TransitionStore* store_ = nullptr;
  const Env* env_ = nullptr;
  long long train_steps_ = 0;
  bool acting_only_ = false;  // LearnerUse::kAct
  nn::Matrix act_x_;
  float v_scale_ = 1.0f;  // 1 (joint) or 1/N (per_uav) on v_int in the primary target
  PhaseTimes times_;
};

std::unique_ptr<Learner> MakeMultiAgentDqn(const LearnerConfig& cfg,
                                           const replay::ReplayConfig& rcfg,
                                           const world::World& world, uint64_t seed, int threads,
                                           LearnerUse use = LearnerUse::kTrain);

}  // namespace sert::agents
