// Paired statistics of the fault experiments (DESIGN.md §5-6; paper §5.7, Table 2): the
// runs of one seed fly the same networks (trained alike from the same seed) on the same
// evaluation episodes, so two executions are compared episode by episode rather than by
// their means over seeds:
//   plus_vs_stale      SERT-DQN+ − SERT-DQN under the condition's faults, per episode;
//   faults_vs_nofault  each algorithm with the faults − the same networks (or planner) on
//                      the same episodes without them (run_one.h's episodes_nofault);
//   learned_vs_planners  each learned algorithm − each planner of the spec, per episode (in a
//                      spec of planners only: its first planner − each other one).
// Each comparison gives, per metric, the mean difference over the episode pairs (pooled over
// seeds) with the half-width of its 95 % Student-t interval (stats.h), the same over the
// per-seed mean differences, and wins / ties / losses of the first against the second
// (lower is better except for HigherIsBetter metrics, report.h). Coverage time is also
// compared on the pairs where both finished (coverage_time_s_both_finish), since an episode
// that fails reports the endurance bound.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sert/experiments/spec.h"

namespace sert::experiments {

struct PairedStats {
  int n = 0;        // pairs
  double mean = 0;  // mean of a − b
  double std = 0;   // sample standard deviation of a − b
  double ci95 = 0;  // half-width of the 95 % interval of the mean
  int wins = 0;     // a better than b
  int ties = 0;
  int losses = 0;
};

// a[k] − b[k] over k (a and b of equal length).
PairedStats PairedOf(const std::vector<double>& a, const std::vector<double>& b,
                     bool higher_is_better);

// summary.json's "paired" object: {"statistic", "plus_vs_stale": [...],
// "faults_vs_nofault": [...]}; both lists empty where no run evaluated under faults.
nlohmann::json PairedSummary(const ExperimentSpec& spec,
                             const std::vector<nlohmann::json>& results);

// report.md's section of the paired comparisons ("" when there are none).
std::string PairedMarkdown(const nlohmann::json& paired);

}  // namespace sert::experiments
