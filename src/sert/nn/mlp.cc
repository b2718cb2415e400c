// MLP forward and backward (see mlp.h).
#include "sert/nn/mlp.h"

#include <fmt/format.h>

#include <utility>

#include "sert/core/error.h"

namespace sert::nn {

Mlp::Mlp(ParamStore& store, const std::string& name, std::vector<int> sizes, int max_batch,
         uint64_t seed, MlpOptions options)
    : sizes_(std::move(sizes)) {
  SERT_CHECK(sizes_.size() >= 2);
  Rng rng(seed);
  const size_t n = sizes_.size() - 1;
  layers_.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const Activation activation = k + 1 == n ? options.output : options.hidden;
    layers_.emplace_back(store, fmt::format("{}.{}", name, k), sizes_[k], sizes_[k + 1], activation,
                         max_batch, rng);
  }
  param_begin_ = layers_.front().ParamBegin();
  param_end_ = layers_.back().ParamEnd();
  layers_.front().SetSparseInput(options.sparse_input, options.sparse_max_density);
  identity_output_ = options.output == Activation::kIdentity;
  SetOutputPrior(options.prior_offset, options.prior_weight);
}

void Mlp::SetOutputPrior(int offset, float weight) {
  if (weight != 0) {
    SERT_CHECK(identity_output_);
    SERT_CHECK(offset >= 0 && offset + sizes_.back() <= sizes_.front());
  }
  prior_offset_ = weight != 0 ? offset : 0;
  prior_weight_ = weight;
}

ConstMatrixMap Mlp::Forward(const ConstMatrixRef& x) {
  layers_.front().Forward(x);
  for (size_t k = 1; k < layers_.size(); ++k) layers_[k].Forward(layers_[k - 1].Output());
  if (prior_weight_ != 0) {
    layers_.back().MutableOutput().noalias() +=
        prior_weight_ * x.middleRows(prior_offset_, sizes_.back());
  }
  return Output();
}

void Mlp::Backward(const ConstMatrixRef& d_out, bool want_input_grad) {
  const size_t n = layers_.size();
  layers_[n - 1].Backward(d_out, /*want_input_grad=*/n > 1 || want_input_grad);
  for (size_t k = n - 1; k-- > 0;) {
    layers_[k].Backward(layers_[k + 1].InputGrad(), /*want_input_grad=*/k > 0 || want_input_grad);
  }
  if (want_input_grad && prior_weight_ != 0) {
    layers_.front().MutableInputGrad().middleRows(prior_offset_, sizes_.back()).noalias() +=
        prior_weight_ * d_out;
  }
}

}  // namespace sert::nn
