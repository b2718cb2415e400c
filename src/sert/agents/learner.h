// The learner interface of agents/ (DESIGN.md §4): one family for SERT-DQN, MADQN, QMIX and
// VDN, built by MakeLearner from its config. A learner owns the per-UAV primary Q-networks
// (and the mixer where the algorithm has one), their targets and optimisers; the training
// loop (train/) owns the environment and the replay store and calls, per environment step,
// Act for each UAV in index order and TrainStep after the store took the transition.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sert/agents/learner_config.h"
#include "sert/core/rng.h"
#include "sert/replay/sampler.h"
#include "sert/replay/transition_store.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"

namespace sert::agents {

using world::Env;
using world::Move;

// Losses of one training step (NaN where the algorithm has no such loss).
struct TrainStats {
  double primary_loss = 0;       // mean over networks (MADQN/SERT-DQN) or the joint TD loss
  double intermediate_loss = 0;  // SERT-DQN's intermediate network
  double margin_loss = 0;        // DQfD's large-margin loss on demonstrations (NaN: none)
  bool trained = false;
};

// Wall time spent in each phase of TrainStep since the learner was made (bench/: the
// per-phase breakdown of a training step).
struct PhaseTimes {
  double sample_s = 0;   // a. batches, with the similarity sampler's TD scoring
  double targets_s = 0;  // b. bootstrap values on the next states, SERT's v_int
  double updates_s = 0;  // c. the primary updates and the mixer's
  double sync_s = 0;     // d. the soft target updates
};

class Learner {
 public:
  virtual ~Learner() = default;

  virtual const LearnerConfig& config() const = 0;
  virtual world::ObsKind obs_kind() const = 0;
  // The frame of the local observations (config().observation); the replay store encodes
  // with the same frame.
  world::ObsSpec obs_frame() const { return config().Frame(); }
  virtual int num_uavs() const = 0;

  // Q_i(s_i, ·) of UAV `uav` in env's current decision phase (masked moves included).
  virtual void QValues(const Env& env, int uav, std::array<float, 4>& q) = 0;
  // ε-greedy over the legal moves (paper §4.2), or with learner.safe_moves over ActionMask's.
  virtual Move Act(const Env& env, int uav, double epsilon, Rng& rng) = 0;
  // The moves the policy chooses among in `view`, given the environment's legal ones: `legal`,
  // or with learner.safe_moves those the UAV does not know to be blocked (world::SafeMoves).
  // Every executor of a trained network (fault/) masks with it.
  uint8_t ActionMask(const world::LocalView& view, uint8_t legal) const {
    return config().safe_moves ? world::SafeMoves(view, legal) : legal;
  }

  // Values on views the caller builds, for execution away from the training env's own views
  // (fault/: the UGV's shadow of a lost UAV, the policy bank after a failure; paper §4.5,
  // §5.7.1): q[k] = Q_{nets[k]}(views[k], ·) for every k. Where the learner has SERT-DQN's
  // intermediate network and `global` is given (num_uavs() slots), also w = w(S) >= 0, the
  // mixing weights of Q_int(S, A) = Σ_i w_i(S) Q_i (num_uavs() entries), and returns true;
  // otherwise (no such network, or one not trained for this grid and fleet) leaves w untouched
  // and returns false.
  virtual bool ViewValues(std::span<const int> nets, std::span<const world::LocalView> views,
                          const world::GlobalView* global, std::span<std::array<float, 4>> q,
                          std::span<float> w) = 0;

  // One training step on `store` (SERT-DQN: primaries with the λ-blended target and the
  // intermediate network; MADQN: independent DQNs; QMIX/VDN: the joint TD loss), then the
  // periodic target update. `env` supplies each UAV's current state (similarity replay).
  // Throws NumericError naming the network and step on NaN/Inf.
  virtual TrainStats TrainStep(const replay::TransitionStore& store, const Env& env) = 0;
  // One training step on the store's demonstrations only (DQfD's pre-training phase, before
  // the first environment step): every batch slot is a demonstration. Counts as a training
  // step (targets, schedules).
  virtual TrainStats PretrainStep(const replay::TransitionStore& store) = 0;
  virtual long long train_steps() const = 0;
  virtual PhaseTimes phase_times() const = 0;

  // Copies the primary networks of another run's model (a curriculum: a window-frame shared
  // network trained on a small grid carries on to a larger one), and its mixer where that fits
  // (the same algorithm, state and fleet, and the grid unless the state is the summary);
  // targets follow. InputError naming the file when its primary networks do not have this
  // learner's layout.
  virtual void InitFrom(const std::string& model_path) = 0;

  // The trained model (all online networks) as safetensors with metadata.
  virtual void SaveModel(const std::string& path,
                         const std::map<std::string, std::string>& metadata) const = 0;
  // Returns the file's metadata; throws InputError on a missing, truncated or mismatched file.
  // A model trained on another grid or fleet loads where its networks fit this learner's (the
  // window observation on any grid, a shared network with any fleet): the primary networks
  // only, and MixerTrained() turns false.
  virtual std::map<std::string, std::string> LoadModel(const std::string& path) = 0;
  // Flies the networks with move prior β instead of the learner.move_prior they were trained
  // with (the window frame only; 0 removes it): each move's Q-value plus β times the
  // observation's scalar for that move toward the nearest cell left. For execution
  // (`sert eval --move-prior`); config().move_prior follows, so a saved model says what its
  // networks compute. InputError for another frame or β outside [0, kMaxMovePrior].
  virtual void SetMovePrior(double beta) = 0;
  // Whether the mixing network holds trained weights for this learner's grid and fleet (false
  // after loading a model of another size; ViewValues then gives no mixing weights).
  virtual bool MixerTrained() const { return true; }
  // Everything needed to resume exactly: networks, targets, Adam moments, RNG streams,
  // counters (safetensors file + metadata).
  virtual void SaveState(const std::string& path) const = 0;
  virtual void LoadState(const std::string& path) = 0;
};

// Builds the learner of cfg.algo for `world`'s grid and fleet size; every initial weight and
// random choice flows from `seed`. `threads` workers run independent updates in parallel
// with results identical to one thread.
// What a learner is built for: training (everything), or acting only (kAct: the primary
// networks, no mixer, no training step), e.g. a model flown on another grid or fleet, where
// the mixer, whose input is the whole grid, would hold no trained weights.
enum class LearnerUse : uint8_t { kTrain, kAct };
std::unique_ptr<Learner> MakeLearner(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                                     const world::World& world, uint64_t seed, int threads,
                                     LearnerUse use = LearnerUse::kTrain);

}  // namespace sert::agents
