// Shared helpers of the nn tests: seeded random batches and a scalar probe of a network's
// output, L = Σ c ⊙ Y in double, whose gradient with respect to Y is c.
#pragma once

#include <cstdint>

#include "sert/core/rng.h"
#include "sert/nn/eigen_types.h"

namespace sert::nn::testutil {

inline Matrix RandomMatrix(int rows, int cols, Rng& rng, float scale = 1.0f) {
  Matrix m(rows, cols);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = scale * (2 * rng.UniformFloat() - 1);
  return m;
}

// 0/1 entries with the given probability of a one: the shape of the observation planes.
inline Matrix RandomPlanes(int rows, int cols, double density, Rng& rng) {
  Matrix m(rows, cols);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = rng.Bernoulli(density) ? 1.0f : 0.0f;
  return m;
}

inline double Probe(const ConstMatrixRef& y, const Matrix& c) {
  return (y.cast<double>().array() * c.cast<double>().array()).sum();
}

// max |a − b| / (atol + rtol·|b|) over the entries.
inline double ScaledError(const ConstMatrixRef& a, const ConstMatrixRef& b, double rtol,
                          double atol) {
  return ((a - b).cast<double>().array().abs() / (atol + rtol * b.cast<double>().array().abs()))
      .maxCoeff();
}

}  // namespace sert::nn::testutil
