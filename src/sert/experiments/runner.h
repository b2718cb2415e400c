// The experiment runner (DESIGN.md §6): runs a spec's runs on a small pool of worker threads
// (each takes a whole train + evaluation run with one thread inside, so the cores run
// independent seeds side by side), trains each distinct training (config and seed) once and
// evaluates it under every algorithm that shares it (SERT-DQN and SERT-DQN+: the first run
// trains, the others get a copy of its training folder), skips runs that already finished (each
// leaves OUT/runs/ID/result.json), resumes a killed run's training from its checkpoint, and at the
// end writes the aggregates, plots and report. A killed experiment rerun with the same
// command loses at most the runs in progress. Output folder:
//   OUT/experiment.json  the spec as run: size, seeds, conditions, axes, plots, shard
//   OUT/runs/ID/         one run (run_one.h)
//   OUT/results.csv, summary.json, learning_curves.csv, coverage_curves.csv, paths/
//   OUT/*.png, *.svg     the spec's plots
//   OUT/report.md
// `MergeExperiments` combines the folders of shards (`--shard I/N`) into one.
// `RunOptions::reuse_training` names other experiments' output folders: a run whose training
// config equals that of a finished training there copies it instead of training (one seed's
// network on one condition is the same in fig5-6, fig9-10 and fig11-12), a policy bank member
// by member (fig15-17's 2-UAV member is fig5-6's network), and is evaluated here under this
// experiment's evaluation.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "sert/experiments/run_plan.h"
#include "sert/experiments/spec.h"

namespace sert::experiments {

struct RunOptions {
  bool quick = false;
  int seeds = 0;               // 0: the size's
  int train_episodes = 0;      // per learned run; 0: the size's
  std::string learner_preset;  // "": agents::kDefaultLearnerPreset
  int jobs = 2;                // runs in parallel
  Shard shard;
  bool plots = true;
  // Experiment output folders whose finished trainings (runs, and policy banks' members) a
  // run with the same training config copies instead of training (run.json's config_hash).
  std::vector<std::string> reuse_training;
  std::string command;  // for the report
  // Stop after this many newly finished runs (tests of resume); 0: all.
  int max_new_runs = 0;
  // Called after each run finishes (under a lock), e.g. to print a line.
  std::function<void(int finished, int total, const std::string& line)> on_run;
};

struct ExperimentOutcome {
  int runs_total = 0;    // in this shard
  int runs_skipped = 0;  // finished before this invocation
  int runs_new = 0;      // finished now
  // Of runs_new: learned runs that used the training of an earlier run of the shard with the
  // same training config and seed (SERT-DQN+ that of SERT-DQN, say) instead of training.
  int trainings_shared = 0;
  // Training folders (a run's, or a bank member's) copied from a reuse_training folder.
  int trainings_reused = 0;
  int runs_diverged = 0;  // of all finished
  bool complete = false;  // every run of the shard finished
  double wall_s = 0;
  std::string plot_error;      // "" when the plots were made (or not asked for)
  bool plots_written = false;  // the plots were asked for and made
};

ExperimentOutcome RunExperiment(const ExperimentSpec& spec, const RunOptions& options,
                                const std::string& out_dir);

// Copies the runs of the shard folders `dirs` (each written by RunExperiment of `spec` with
// the same size and seeds) into `out_dir` and writes the aggregates, plots and report.
ExperimentOutcome MergeExperiments(const ExperimentSpec& spec, const std::vector<std::string>& dirs,
                                   const std::string& out_dir, bool plots,
                                   const std::string& command);

// The experiment name recorded in a folder's experiment.json (InputError when it has none).
std::string ExperimentNameIn(const std::string& dir);

}  // namespace sert::experiments
