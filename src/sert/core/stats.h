// Sample statistics of a series of values (DESIGN.md §6 summaries): count, mean, sample
// standard deviation (n − 1 in the denominator; 0 for fewer than two values), min and max.
// The one helper behind the episode summaries (planners/rollout.cc), the fault summaries
// (fault/fault_runner.cc) and the statistics over seeds (experiments/stats.cc). Sums run in
// double in the order given, so the same values give the same bits.
#pragma once

#include <span>

namespace sert {

struct SampleStats {
  int n = 0;
  double mean = 0;
  double std = 0;
  double min = 0;
  double max = 0;
};

// All zero for an empty series.
SampleStats Describe(std::span<const double> xs);

}  // namespace sert
