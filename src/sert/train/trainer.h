// The training loop (DESIGN.md §1 `train`; paper Algorithm 1), reading top to bottom like a
// CleanRL script: reset, act (ε-greedy, UAVs in index order), step, store, sample, update,
// sync targets, log. It owns the run directory:
//   RUN_DIR/config.toml         the fully resolved config
//   RUN_DIR/run.json            algo, seed, fleet, grid, config hash, status, wall time
//   RUN_DIR/learning_curve.csv  per episode: return, coverage time, overlap, success, ε, losses
//   RUN_DIR/checkpoint/         the last checkpoint (learner state, replay, loop state),
//                               replaced atomically every train.checkpoint_every episodes
//   RUN_DIR/model.safetensors   the final model
// `Resume` continues from the last checkpoint and ends with exactly the result of an
// uninterrupted run with the same seed.
#pragma once

#include <memory>
#include <string>

#include "sert/train/run_config.h"
#include "sert/world/world.h"

namespace sert::train {

struct TrainOptions {
  bool progress = true;  // a progress bar when stdout is a terminal
  // Stop after this many episodes of this invocation (tests of resume); 0 = run to the end.
  int stop_after = 0;
};

struct TrainOutcome {
  int episodes_done = 0;
  bool finished = false;
  double wall_s = 0;
  double success_rate_last100 = 0;
};

// Starts a new run in `run_dir` (which must not hold a run yet).
TrainOutcome Train(const RunConfig& cfg, const std::string& config_base_dir,
                   const std::string& run_dir, const TrainOptions& options = {});

// Continues the run in `run_dir` from its last checkpoint.
TrainOutcome Resume(const std::string& run_dir, const TrainOptions& options = {});

// Reads a run directory's resolved config (InputError naming the file when missing/bad).
RunConfig ReadRunConfig(const std::string& run_dir);

}  // namespace sert::train
