// A multi-layer perceptron of Dense layers (DESIGN.md §4): sizes {in, h1, ..., out}, one
// activation on the hidden layers (ReLU by default) and one on the output layer (identity by
// default; the SERT hypernetwork, paper §4.1.1, uses ReLU there too).
//
//   primary Q-network (paper Table 1):  Mlp(store, "q", {in, 128, 64, 4}, 64, seed)
//
// Layer k registers "<name>.<k>.weight" [sizes[k+1], sizes[k]] and "<name>.<k>.bias"; the
// initialisation draws from Rng(seed) layer by layer. The first layer takes the sparse path of
// dense.h on sparse batches (MlpOptions::sparse_input). Forward keeps a pointer to its input
// until Backward (see dense.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sert/nn/dense.h"

namespace sert::nn {

struct MlpOptions {
  Activation hidden = Activation::kRelu;          // activation of every hidden layer
  Activation output = Activation::kIdentity;      // activation of the output layer
  SparseInput sparse_input = SparseInput::kAuto;  // first layer only
  float sparse_max_density = kDefaultSparseMaxDensity;
  // A fixed prior on the outputs (identity output only): output row a of column b gets
  // prior_weight * x(prior_offset + a, b) added. It has no parameters, so the parameter
  // gradients are unchanged; the input gradient gets its term (0: none).
  int prior_offset = 0;
  float prior_weight = 0;
};

class Mlp {
 public:
  Mlp(ParamStore& store, const std::string& name, std::vector<int> sizes, int max_batch,
      uint64_t seed, MlpOptions options = {});
  Mlp(const Mlp&) = delete;
  Mlp& operator=(const Mlp&) = delete;
  Mlp(Mlp&&) = default;
  Mlp& operator=(Mlp&&) = default;

  // x [in, B] → [out, B], valid until the next Forward.
  ConstMatrixMap Forward(const ConstMatrixRef& x);
  // d_out [out, B] of the last Forward; accumulates parameter gradients. The input gradient
  // (InputGrad) is computed only when asked for: a first layer fed with observations has no
  // use for it.
  void Backward(const ConstMatrixRef& d_out, bool want_input_grad = false);

  // Replaces the output prior of MlpOptions (weight 0 removes it): execution may fly trained
  // weights with another prior than they were trained with.
  void SetOutputPrior(int offset, float weight);
  float OutputPriorWeight() const { return prior_weight_; }

  ConstMatrixMap Output() const { return layers_.back().Output(); }
  ConstMatrixMap InputGrad() const { return layers_.front().InputGrad(); }

  int InputSize() const { return sizes_.front(); }
  int OutputSize() const { return sizes_.back(); }
  const std::vector<int>& Sizes() const { return sizes_; }
  int NumLayers() const { return static_cast<int>(layers_.size()); }
  Dense& Layer(int k) { return layers_[static_cast<size_t>(k)]; }
  const Dense& Layer(int k) const { return layers_[static_cast<size_t>(k)]; }
  // Offsets [ParamBegin(), ParamEnd()) of this network's parameters in its store.
  size_t ParamBegin() const { return param_begin_; }
  size_t ParamEnd() const { return param_end_; }

 private:
  std::vector<int> sizes_;
  std::vector<Dense> layers_;
  bool identity_output_ = true;
  int prior_offset_ = 0;
  float prior_weight_ = 0;
  size_t param_begin_ = 0;
  size_t param_end_ = 0;
};

}  // namespace sert::nn
