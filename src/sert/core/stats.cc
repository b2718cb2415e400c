// Mean, sample standard deviation, min and max of a series (see stats.h).
#include "sert/core/stats.h"

#include <algorithm>
#include <cmath>

namespace sert {

SampleStats Describe(std::span<const double> xs) {
  SampleStats s;
  s.n = static_cast<int>(xs.size());
  if (xs.empty()) return s;
  const auto n = static_cast<double>(xs.size());
  double sum = 0;
  for (double x : xs) sum += x;
  s.mean = sum / n;
  double sq = 0;
  for (double x : xs) sq += (x - s.mean) * (x - s.mean);
  s.std = xs.size() > 1 ? std::sqrt(sq / (n - 1)) : 0.0;
  s.min = *std::min_element(xs.begin(), xs.end());
  s.max = *std::max_element(xs.begin(), xs.end());
  return s;
}

}  // namespace sert
