// Central finite-difference gradient checks for the nn tests (DESIGN.md §4: every backward
// pass is checked against finite differences).
//
// The networks are float32 and piecewise linear (ReLU, |x|), so a plain difference can step
// over a kink. Each coordinate is differenced with steps h and h/2: where the two disagree,
// a kink lies within reach and the coordinate is skipped (and counted); elsewhere the
// Richardson combination (4·d(h/2) − d(h))/3 is compared with the analytic gradient. Callers
// assert that few coordinates were skipped, so a wrong gradient cannot hide behind skips.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <string>

namespace sert::nn::testutil {

struct GradCheckStats {
  int checked = 0;
  int skipped = 0;
  double max_error = 0.0;  // max |analytic − numeric| / (atol + rtol·|numeric|)
};

struct GradCheckTolerance {
  double h = 1e-2;
  double rtol = 1e-3;
  double atol = 2e-4;
};

// x: n floats that `loss` reads; analytic: ∂loss/∂x. `what` names them in failures.
inline GradCheckStats CheckGradient(const std::string& what, float* x, const float* analytic,
                                    size_t n, const std::function<double()>& loss,
                                    GradCheckTolerance tol = {}) {
  GradCheckStats stats;
  auto diff = [&](size_t i, double h) {
    const float orig = x[i];
    const auto plus = static_cast<float>(orig + h);
    const auto minus = static_cast<float>(orig - h);
    x[i] = plus;
    const double fp = loss();
    x[i] = minus;
    const double fm = loss();
    x[i] = orig;
    return (fp - fm) / (static_cast<double>(plus) - static_cast<double>(minus));
  };
  for (size_t i = 0; i < n; ++i) {
    const double d1 = diff(i, tol.h);
    const double d2 = diff(i, tol.h / 2);
    const double bound = tol.atol + tol.rtol * std::abs(d2);
    if (std::abs(d1 - d2) > bound) {
      ++stats.skipped;
      continue;
    }
    const double numeric = (4.0 * d2 - d1) / 3.0;
    const double err = std::abs(static_cast<double>(analytic[i]) - numeric);
    const double scaled = err / (tol.atol + tol.rtol * std::abs(numeric));
    stats.max_error = std::max(stats.max_error, scaled);
    ++stats.checked;
    EXPECT_LE(scaled, 1.0) << what << "[" << i << "]: analytic " << analytic[i] << ", numeric "
                           << numeric;
  }
  return stats;
}

// Most coordinates must be checked.
inline void ExpectFewSkips(const GradCheckStats& s, const std::string& what) {
  EXPECT_GT(s.checked, 0) << what;
  EXPECT_LE(s.skipped, std::max(1, (s.checked + s.skipped) / 10))
      << what << ": " << s.skipped << " coordinates near a kink";
}

}  // namespace sert::nn::testutil
