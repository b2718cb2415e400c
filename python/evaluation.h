// sert.evaluate's engine: the episodes of `sert simulate --planner NAME` or of
// `sert eval --run DIR` (with the same seeds, scenario resolution and execution: a run flies
// its own scenario unless a preset or scenario file is given, sert-dqn+ flies SERT-DQN's
// fault-tolerant execution, a bank's members form the policy bank), returned as the columns
// of their metrics.csv: episode, seed, every world::ScalarMetrics column and, for a run,
// fault::FaultScalars'.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sert::py {

struct MetricsColumns {
  std::vector<int64_t> episode;
  std::vector<uint64_t> seed;
  std::vector<std::string> names;           // the metric columns after episode and seed
  std::vector<std::vector<double>> values;  // [column][episode]
};

struct EvaluateRequest {
  std::string planner;  // exactly one of planner and run
  std::string run;
  std::string algo;  // run only: "" (the run's own) or "sert-dqn+"
  std::string preset;
  std::string scenario_file;
  std::vector<std::string> overrides;
  int episodes = 100;
  uint64_t seed = 1;
  bool loop_guard = false;  // run only: `sert eval --loop-guard` (fault/loop_guard.h)
  int lookahead = 0;        // run only: `sert eval --lookahead K` (fault/learned_lookahead.h)
  // run only: `sert eval --move-prior BETA` (agents::Learner::SetMovePrior); none: the run's
  std::optional<double> move_prior;
};

MetricsColumns Evaluate(const EvaluateRequest& req);

}  // namespace sert::py
