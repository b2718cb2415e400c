// A fully connected layer Y = f(W·X + b) with a hand-written backward pass (DESIGN.md §4).
//
//   W [out, in], b [out]  in a ParamStore, as "<name>.weight" and "<name>.bias", initialised
//                         like PyTorch's nn.Linear: both ~ U(−1/√in, 1/√in)
//   X [in, B] → Y [out, B]  one column per sample, B ≤ max_batch
//
// All buffers are sized for max_batch at construction; Forward and Backward allocate nothing.
// Forward keeps a pointer to X for Backward: X must stay alive and unchanged until then.
// Backward accumulates into the store's gradients (call ParamStore::ZeroGrad between steps).
//
// Sparse input (for a first layer fed with 0/1 planes, see sparse_input.h): kAuto counts the
// nonzeros of each X and takes the sparse path when their share is at most max_density.
#pragma once

#include <string>
#include <utility>

#include "sert/core/rng.h"
#include "sert/nn/activation.h"
#include "sert/nn/eigen_types.h"
#include "sert/nn/params.h"
#include "sert/nn/sparse_input.h"

namespace sert::nn {

enum class SparseInput { kOff, kAuto, kOn };

// Break-even of the sparse and the dense products on 128×1125×64 (measured), with margin.
inline constexpr float kDefaultSparseMaxDensity = 0.35f;

class Dense {
 public:
  Dense(ParamStore& store, const std::string& name, int in, int out, Activation activation,
        int max_batch, Rng& rng);

  void SetSparseInput(SparseInput mode, float max_density = kDefaultSparseMaxDensity);

  // x [in, B] → y [out, B]; the result stays valid until the next Forward.
  ConstMatrixMap Forward(const ConstMatrixRef& x);
  // dy [out, B] of the last Forward. Accumulates dW, db; writes dX when want_input_grad.
  void Backward(const ConstMatrixRef& dy, bool want_input_grad);

  ConstMatrixMap Output() const { return {y_.data(), out_, batch_}; }
  // The output and input-gradient buffers, for a caller that adds a term of its own to an
  // identity output and its input gradient (MlpOptions' prior).
  MatrixMap MutableOutput() { return {y_.data(), out_, batch_}; }
  MatrixMap MutableInputGrad() { return {dx_.data(), in_, batch_}; }
  ConstMatrixMap InputGrad() const { return {dx_.data(), in_, batch_}; }  // [in, B]

  MatrixMap Weight() { return store_->ValueMatrix(w_offset_, out_, in_); }
  ConstMatrixMap Weight() const { return std::as_const(*store_).ValueMatrix(w_offset_, out_, in_); }
  VectorMap Bias() { return store_->ValueVector(b_offset_, out_); }
  ConstVectorMap Bias() const { return std::as_const(*store_).ValueVector(b_offset_, out_); }
  MatrixMap WeightGrad() { return store_->GradMatrix(w_offset_, out_, in_); }
  VectorMap BiasGrad() { return store_->GradVector(b_offset_, out_); }

  int In() const { return in_; }
  int Out() const { return out_; }
  int MaxBatch() const { return max_batch_; }
  int Batch() const { return batch_; }
  Activation activation() const { return activation_; }
  bool LastForwardSparse() const { return last_sparse_; }
  // Offsets [ParamBegin(), ParamEnd()) of W and b in the store.
  size_t ParamBegin() const { return w_offset_; }
  size_t ParamEnd() const { return b_offset_ + static_cast<size_t>(out_); }

 private:
  using InputMap = Eigen::Map<const Matrix, 0, Eigen::OuterStride<>>;
  InputMap Input() const { return {x_, in_, batch_, Eigen::OuterStride<>(x_stride_)}; }
  void BackwardFrom(const ConstMatrixRef& dz, bool want_input_grad);

  ParamStore* store_;
  int in_;
  int out_;
  int max_batch_;
  Activation activation_;
  size_t w_offset_;
  size_t b_offset_;
  int batch_ = 0;
  const float* x_ = nullptr;
  Eigen::Index x_stride_ = 0;
  Matrix y_;   // [out, max_batch]
  Matrix dz_;  // [out, max_batch]
  Matrix dx_;  // [in, max_batch]
  SparseInput sparse_mode_ = SparseInput::kOff;
  float sparse_max_density_ = kDefaultSparseMaxDensity;
  bool last_sparse_ = false;
  SparseInputPattern pattern_;
};

}  // namespace sert::nn
