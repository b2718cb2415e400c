// First-layer products for sparse inputs (DESIGN.md §3, §4). The observations are 0/1 planes
// over the grid (one-hot positions, covered cells, obstacles) plus a few scalars, so most
// entries of a batch X [in, B] are zero. For such X, Y = W·X touches only the columns of W
// that meet a nonzero, and dW += dZ·Xᵀ only those columns of dW.
//
// The pattern is one bit per (input row, sample): for each input row j, the samples where
// X(j, b) ≠ 0. The products walk the rows in order, so each column of W (or dW) is read
// once, sequentially, and applied to the samples that use it; a column is split into chunks
// of at most 64 floats so that it stays in registers. Measured on 128×1125×64 at 10 %
// density: forward 45 µs and weight gradient 40 µs against 210 µs each for the dense GEMM;
// the two break even at about 40-50 % density.
//
// The sums run in a different order than the GEMM's, so results agree with the dense path
// to float rounding, not bit for bit. NaN counts as nonzero; an Inf or NaN weight meeting a
// zero input is skipped where the dense product would give NaN.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/nn/eigen_types.h"

namespace sert::nn {

class SparseInputPattern {
 public:
  SparseInputPattern() = default;
  SparseInputPattern(int rows, int max_batch);

  // Number of nonzero entries of x (vectorised; a few µs for 1125×64).
  int Rows() const { return rows_; }

  static int64_t CountNonzeros(const ConstMatrixRef& x);

  // Records the nonzeros of x [rows, B], B ≤ max_batch.
  void Build(const ConstMatrixRef& x);

  // y [out, B] += w [out, rows] · x, for the x of the last Build.
  void MultiplyAccumulate(const ConstMatrixRef& w, const ConstMatrixRef& x, MatrixRef y) const;
  // dw [out, rows] += dz [out, B] · xᵀ, for the x of the last Build.
  void OuterAccumulate(const ConstMatrixRef& dz, const ConstMatrixRef& x, MatrixRef dw) const;

 private:
  int rows_ = 0;
  int words_ = 0;  // 64-sample words per row
  int batch_ = 0;
  std::vector<uint64_t> bits_;  // [rows][words]
};

}  // namespace sert::nn
