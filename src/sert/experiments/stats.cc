// Mean, standard deviation and 95 % confidence interval over seeds (see stats.h).
#include "sert/experiments/stats.h"

#include <array>
#include <cmath>

#include "sert/core/stats.h"

namespace sert::experiments {

double StudentT975(int dof) {
  // t_{0.975, dof} for dof = 1..30; beyond, the normal quantile is within 2 %.
  static constexpr std::array<double, 30> kT = {
      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return 0;
  if (dof <= 30) return kT[static_cast<size_t>(dof - 1)];
  return 1.960;
}

SeedStats StatsOf(const std::vector<double>& xs) {
  const SampleStats d = Describe(xs);
  SeedStats s;
  s.n = d.n;
  s.mean = d.mean;
  if (s.n < 2) return s;
  s.std = d.std;
  s.ci95 = StudentT975(s.n - 1) * s.std / std::sqrt(static_cast<double>(s.n));
  return s;
}

}  // namespace sert::experiments
