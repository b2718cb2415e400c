// Dense layer forward and backward (see dense.h).
#include "sert/nn/dense.h"

#include <cmath>
#include <utility>

#include "sert/core/error.h"
#include "sert/nn/gemm.h"

namespace sert::nn {

Dense::Dense(ParamStore& store, const std::string& name, int in, int out, Activation activation,
             int max_batch, Rng& rng)
    : store_(&store),
      in_(in),
      out_(out),
      max_batch_(max_batch),
      activation_(activation),
      w_offset_(store.AddMatrix(name + ".weight", out, in)),
      b_offset_(store.AddVector(name + ".bias", out)),
      y_(Matrix::Zero(out, max_batch)),
      dz_(Matrix::Zero(out, max_batch)),
      dx_(Matrix::Zero(in, max_batch)) {
  SERT_CHECK(in > 0 && out > 0 && max_batch > 0);
  // kaiming_uniform_(a = √5) on the weight and the fan-in bound on the bias, as nn.Linear.
  const float bound = 1.0f / std::sqrt(static_cast<float>(in));
  float* w = store.Values().data() + w_offset_;
  for (size_t k = 0; k < static_cast<size_t>(in) * out; ++k) {
    w[k] = bound * (2.0f * rng.UniformFloat() - 1.0f);
  }
  float* b = store.Values().data() + b_offset_;
  for (int k = 0; k < out; ++k) b[k] = bound * (2.0f * rng.UniformFloat() - 1.0f);
}

void Dense::SetSparseInput(SparseInput mode, float max_density) {
  SERT_CHECK(max_density >= 0.0f && max_density <= 1.0f);
  sparse_mode_ = mode;
  sparse_max_density_ = max_density;
  if (mode != SparseInput::kOff && pattern_.Rows() != in_) {
    pattern_ = SparseInputPattern(in_, max_batch_);
  }
}

ConstMatrixMap Dense::Forward(const ConstMatrixRef& x) {
  SERT_CHECK(x.rows() == in_ && x.cols() >= 1 && x.cols() <= max_batch_);
  batch_ = static_cast<int>(x.cols());
  x_ = x.data();
  x_stride_ = x.outerStride();

  last_sparse_ = false;
  if (sparse_mode_ == SparseInput::kOn) {
    last_sparse_ = true;
  } else if (sparse_mode_ == SparseInput::kAuto) {
    const double cells = static_cast<double>(in_) * batch_;
    last_sparse_ = SparseInputPattern::CountNonzeros(x) <= sparse_max_density_ * cells;
  }

  auto y = y_.leftCols(batch_);  // [out, B]
  y.colwise() = Bias();
  if (last_sparse_) {
    pattern_.Build(x);
    pattern_.MultiplyAccumulate(Weight(), x, y);
  } else {
    TiledGemm(y, Weight(), x, /*accumulate=*/true);
  }
  ApplyActivation(activation_, y);
  return Output();
}

void Dense::Backward(const ConstMatrixRef& dy, bool want_input_grad) {
  SERT_CHECK(batch_ > 0 && dy.rows() == out_ && dy.cols() == batch_);
  if (activation_ == Activation::kIdentity) {
    BackwardFrom(dy, want_input_grad);
    return;
  }
  auto dz = dz_.leftCols(batch_);  // [out, B]
  ActivationBackward(activation_, y_.leftCols(batch_), dy, dz);
  BackwardFrom(dz, want_input_grad);
}

void Dense::BackwardFrom(const ConstMatrixRef& dz, bool want_input_grad) {
  BiasGrad() += dz.rowwise().sum();
  if (last_sparse_) {
    pattern_.OuterAccumulate(dz, Input(), WeightGrad());
  } else {
    TiledGemm(WeightGrad(), dz, Input().transpose(), /*accumulate=*/true);
  }
  if (want_input_grad) {
    TiledGemm(dx_.leftCols(batch_), Weight().transpose(), dz, /*accumulate=*/false);
  }
}

}  // namespace sert::nn
