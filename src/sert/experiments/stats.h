// Statistics over seeds for the summaries (DESIGN.md §6): the mean of per-seed means, their
// sample standard deviation and the half-width of the 95 % confidence interval of the mean,
// t_{0.975, n-1} · sd / √n (Student's t; 0 for a single seed, where no interval exists).
#pragma once

#include <vector>

namespace sert::experiments {

struct SeedStats {
  int n = 0;
  double mean = 0;
  double std = 0;
  double ci95 = 0;  // half-width
};

SeedStats StatsOf(const std::vector<double>& per_seed);

// Two-sided 95 % quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double StudentT975(int dof);

}  // namespace sert::experiments
