// Sparse first-layer products (see sparse_input.h).
#include "sert/nn/sparse_input.h"

#include <algorithm>
#include <bit>

#include "sert/core/error.h"

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace sert::nn {
namespace {

// Bit i set where p[i] != 0 (NaN included), i < 8.
inline uint32_t NonzeroMask8(const float* p) {
#if defined(__AVX__)
  const __m256 v = _mm256_loadu_ps(p);
  return static_cast<uint32_t>(
      _mm256_movemask_ps(_mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_NEQ_UQ)));
#else
  uint32_t m = 0;
  for (int i = 0; i < 8; ++i) m |= static_cast<uint32_t>(p[i] != 0.0f) << i;
  return m;
#endif
}

// Fixed-size chunk of a column: R floats, R ≤ 64, so the compiler keeps it in registers.
// R = Eigen::Dynamic handles the last < 8 rows (MaxR bounds it without heap storage).
template <int R, int MaxR = R>
using Chunk = Eigen::Matrix<float, R, 1, Eigen::ColMajor, MaxR, 1>;

// y[:, b] += Σ_j x(j, b) · w[:, j] over the recorded rows j of each sample b (ascending),
// on the n output rows that w and y point at; y[:, b] stays in registers.
template <int R, int MaxR = R>
void MultiplyCols(const float* w, Eigen::Index ldw, const float* x, Eigen::Index ldx, float* y,
                  Eigen::Index ldy, const int32_t* start, const int32_t* rows, int batch,
                  Eigen::Index n) {
  using C = Chunk<R, MaxR>;
  for (int b = 0; b < batch; ++b) {
    if (start[b] == start[b + 1]) continue;
    Eigen::Map<C> yb(y + b * ldy, n);
    C acc = yb;
    const float* xb = x + b * ldx;
    for (int32_t k = start[b]; k < start[b + 1]; ++k) {
      const int32_t j = rows[k];
      acc.noalias() += xb[j] * Eigen::Map<const C>(w + j * ldw, n);
    }
    yb = acc;
  }
}

// dw[:, j] += Σ_b x(j, b) · dz[:, b] over the recorded samples b of each input row j, on the
// n output rows that dz and dw point at.
template <int R, int MaxR = R>
void OuterRows(const float* dz, Eigen::Index ldz, const float* x, Eigen::Index ldx, float* dw,
               Eigen::Index ldw, const uint64_t* bits, int rows, int words, Eigen::Index n) {
  using C = Chunk<R, MaxR>;
  for (int j = 0; j < rows; ++j) {
    const uint64_t* row_bits = bits + static_cast<size_t>(j) * words;
    bool any = false;
    for (int k = 0; k < words; ++k) any |= row_bits[k] != 0;
    if (!any) continue;
    Eigen::Map<C> dwj(dw + j * ldw, n);
    C acc = dwj;
    for (int k = 0; k < words; ++k) {
      for (uint64_t m = row_bits[k]; m != 0; m &= m - 1) {
        const Eigen::Index b = 64 * k + std::countr_zero(m);
        acc.noalias() += x[b * ldx + j] * Eigen::Map<const C>(dz + b * ldz, n);
      }
    }
    dwj = acc;
  }
}

// Splits the output rows into chunks of 64, 32, 16, 8 and a tail, calling Kernel on each.
template <template <int, int> class Kernel, typename... Args>
void ForEachChunk(Eigen::Index out, Args... args) {
  Eigen::Index r = 0;
  for (; r + 64 <= out; r += 64) Kernel<64, 64>::Run(r, 64, args...);
  if (r + 32 <= out) {
    Kernel<32, 32>::Run(r, 32, args...);
    r += 32;
  }
  if (r + 16 <= out) {
    Kernel<16, 16>::Run(r, 16, args...);
    r += 16;
  }
  if (r + 8 <= out) {
    Kernel<8, 8>::Run(r, 8, args...);
    r += 8;
  }
  if (r < out) Kernel<Eigen::Dynamic, 8>::Run(r, out - r, args...);
}

template <int R, int MaxR>
struct MultiplyKernel {
  static void Run(Eigen::Index r0, Eigen::Index n, const ConstMatrixRef* w, const ConstMatrixRef* x,
                  MatrixRef* y, const int32_t* start, const int32_t* rows, int batch) {
    MultiplyCols<R, MaxR>(w->data() + r0, w->outerStride(), x->data(), x->outerStride(),
                          y->data() + r0, y->outerStride(), start, rows, batch, n);
  }
};

template <int R, int MaxR>
struct OuterKernel {
  static void Run(Eigen::Index r0, Eigen::Index n, const ConstMatrixRef* dz,
                  const ConstMatrixRef* x, MatrixRef* dw, const uint64_t* bits, int rows,
                  int words) {
    OuterRows<R, MaxR>(dz->data() + r0, dz->outerStride(), x->data(), x->outerStride(),
                       dw->data() + r0, dw->outerStride(), bits, rows, words, n);
  }
};

}  // namespace

SparseInputPattern::SparseInputPattern(int rows, int max_batch)
    : rows_(rows),
      words_((max_batch + 63) / 64),
      bits_(static_cast<size_t>(rows) * static_cast<size_t>((max_batch + 63) / 64), 0),
      col_start_(static_cast<size_t>(max_batch) + 1, 0),
      col_rows_(std::make_unique_for_overwrite<int32_t[]>(static_cast<size_t>(rows) *
                                                          static_cast<size_t>(max_batch))) {
  SERT_CHECK(rows > 0 && max_batch > 0);
}

int64_t SparseInputPattern::CountNonzeros(const ConstMatrixRef& x) {
  int64_t count = 0;
  const Eigen::Index rows = x.rows();
  for (Eigen::Index b = 0; b < x.cols(); ++b) {
    const float* col = x.data() + b * x.outerStride();
    Eigen::Index r = 0;
    for (; r + 8 <= rows; r += 8) count += std::popcount(NonzeroMask8(col + r));
    for (; r < rows; ++r) count += col[r] != 0.0f;
  }
  return count;
}

void SparseInputPattern::Build(const ConstMatrixRef& x) {
  SERT_CHECK(x.rows() == rows_ && x.cols() >= 1 && x.cols() <= 64 * Eigen::Index{words_});
  batch_ = static_cast<int>(x.cols());
  std::fill(bits_.begin(), bits_.end(), 0);
  int32_t count = 0;
  for (Eigen::Index b = 0; b < x.cols(); ++b) {
    const float* col = x.data() + b * x.outerStride();
    uint64_t* word = bits_.data() + b / 64;
    const uint64_t bit = uint64_t{1} << (b % 64);
    col_start_[static_cast<size_t>(b)] = count;
    Eigen::Index r = 0;
    for (; r + 8 <= rows_; r += 8) {
      for (uint32_t m = NonzeroMask8(col + r); m != 0; m &= m - 1) {
        const auto j = static_cast<int32_t>(r + std::countr_zero(m));
        word[j * words_] |= bit;
        col_rows_[count++] = j;
      }
    }
    for (; r < rows_; ++r) {
      if (col[r] != 0.0f) {
        word[r * words_] |= bit;
        col_rows_[count++] = static_cast<int32_t>(r);
      }
    }
  }
  col_start_[static_cast<size_t>(x.cols())] = count;
}

void SparseInputPattern::MultiplyAccumulate(const ConstMatrixRef& w, const ConstMatrixRef& x,
                                            MatrixRef y) const {
  SERT_CHECK(w.cols() == rows_ && x.rows() == rows_ && x.cols() == batch_);
  SERT_CHECK(y.rows() == w.rows() && y.cols() == batch_);
  ForEachChunk<MultiplyKernel>(w.rows(), &w, &x, &y, col_start_.data(), col_rows_.get(), batch_);
}

void SparseInputPattern::OuterAccumulate(const ConstMatrixRef& dz, const ConstMatrixRef& x,
                                         MatrixRef dw) const {
  SERT_CHECK(dw.cols() == rows_ && x.rows() == rows_ && x.cols() == batch_);
  SERT_CHECK(dz.rows() == dw.rows() && dz.cols() == batch_);
  ForEachChunk<OuterKernel>(dw.rows(), &dz, &x, &dw, bits_.data(), rows_, words_);
}

}  // namespace sert::nn
