// The training loop of train/trainer.h (DESIGN.md §1 `train`; paper Algorithm 1), internal to
// train/: one run's environment, learner, replay store and loop state, what a checkpoint
// restores, and the run directory files the loop writes. training_loop.cc holds the loop
// (reset, act, step, store, sample, update, sync targets, log), loop_checkpoint.cc its
// checkpoints; trainer.cc starts and resumes runs.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>

#include "sert/agents/learner.h"
#include "sert/core/rng.h"
#include "sert/replay/transition_store.h"
#include "sert/train/midmission_start.h"
#include "sert/train/run_config.h"
#include "sert/train/trainer.h"
#include "sert/world/env.h"
#include "sert/world/policy.h"
#include "sert/world/world.h"

namespace sert::train {

// No wall-clock column: the curve is a pure function of the config and seed, so a resumed
// run's curve is byte-identical to an uninterrupted one (wall time is in run.json).
inline constexpr const char* kCurveHeader =
    "episode,steps,return,coverage_time_s,overlap_cells,success,covered_fraction,lb_gap,"
    "epsilon,primary_loss,intermediate_loss,train_steps\n";

// Everything of the loop that a checkpoint must restore besides learner and replay.
struct LoopState {
  int episode = 0;          // episodes finished
  long long env_steps = 0;  // environment steps taken
  std::array<uint64_t, 4> act_rng{};
  double wall_s = 0;               // the whole run's, setup_wall_s included
  double setup_wall_s = 0;         // curriculum load, demonstrations and pre-training (0: none or
                                   // unknown, a checkpoint written before it was recorded)
  std::deque<int> recent_success;  // last 100 episodes
};

// train.grid_sides: the run's scenario on a square grid of each side, the [area]'s cell kept
// (empty without the key). InputError where a side cannot hold the scenario.
std::vector<std::shared_ptr<const world::World>> SideWorlds(const RunConfig& cfg,
                                                            const world::World& area);

// RUN_DIR/run.json (trainer.h) with `status` ("running", "finished", "diverged").
void WriteRunJson(const std::string& run_dir, const RunConfig& cfg, const world::World& w,
                  const std::string& status, const LoopState& loop, const std::string& error = "");

class TrainingLoop {
 public:
  TrainingLoop(RunConfig cfg, std::string run_dir, TrainOptions options);

  // A new run: config.toml, run.json, the curriculum's networks, the demonstrations and the
  // pre-training on them.
  void StartFresh();
  // The state of the run directory's last checkpoint, every file validated before use.
  void LoadCheckpoint();
  // Trains to train.episodes (or options.stop_after episodes of this call), checkpointing every
  // train.checkpoint_every episodes and at the end, where it saves the model.
  TrainOutcome Run();

 private:
  double SuccessRate() const;
  // NumericError (and `tmp` removed) where the learner state in `file` holds a non-finite value.
  void CheckFiniteState(const std::filesystem::path& file, const std::filesystem::path& tmp) const;
  // Writes the checkpoint into a fresh folder, then swaps it in, so a kill at any moment
  // leaves the previous checkpoint or the new one, never a mix.
  void Checkpoint();

  RunConfig cfg_;
  agents::LearnerChoices choices_;  // cfg_.learner's, parsed once
  std::string run_dir_;
  TrainOptions options_;
  std::shared_ptr<const world::World> world_;  // the [area]'s: the learner's and run.json's
  // The grids the episodes fly (train.grid_sides, else world_ alone), an environment for each
  // and, with expert_mix > 0 or expert_labels, the demonstrating planner on each.
  std::vector<std::shared_ptr<const world::World>> worlds_;
  std::vector<std::unique_ptr<world::Env>> envs_;
  std::vector<std::unique_ptr<world::Policy>> teachers_;
  std::unique_ptr<agents::Learner> learner_;
  replay::TransitionStore store_;
  Rng act_rng_;
  MidMissionStart midmission_;
  LoopState loop_;
  int checkpoint_episode_ = 0;  // episodes in the checkpoint on disk (0: none yet)
  std::string curve_;
};

}  // namespace sert::train
