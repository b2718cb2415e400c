// Element-wise activations of the dense layers (DESIGN.md §4): ReLU (the Q-networks and the
// SERT hypernetwork, paper §4.1), ELU with alpha = 1 (QMIX's mixing layer, Rashid et al.
// 2018) and the identity. Each derivative is written in terms of the activation's OUTPUT,
// so a layer keeps only Y for its backward pass:
//   ReLU:  y > 0 ? 1 : 0           (PyTorch's convention: 0 at the kink)
//   ELU:   y > 0 ? 1 : y + 1       (d/dz (e^z − 1) = e^z = y + 1)
#pragma once

#include <string_view>

#include "sert/nn/eigen_types.h"

namespace sert::nn {

enum class Activation { kIdentity, kRelu, kElu };

std::string_view ActivationName(Activation activation);

// y ← f(y) in place. Eigen 3.4 does not vectorise select(), so ELU is written as
// max(y, 0) + expm1(min(y, 0)), which is the same number for every y.
inline void ApplyActivation(Activation activation, Eigen::Ref<Matrix> y) {
  switch (activation) {
    case Activation::kIdentity:
      return;
    case Activation::kRelu:
      y = y.cwiseMax(0.0f);
      return;
    case Activation::kElu:
      y = y.array().max(0.0f) + y.array().min(0.0f).expm1();
      return;
  }
}

// dz = dy ⊙ f'(z), with f'(z) taken from y = f(z). dz may alias dy.
inline void ActivationBackward(Activation activation, const ConstMatrixRef& y,
                               const ConstMatrixRef& dy, Eigen::Ref<Matrix> dz) {
  switch (activation) {
    case Activation::kIdentity:
      dz = dy;
      return;
    case Activation::kRelu:
      // A plain loop: the compiler vectorises the conditional, Eigen's select() would not.
      for (Eigen::Index b = 0; b < y.cols(); ++b) {
        const float* yc = y.col(b).data();
        const float* dyc = dy.col(b).data();
        float* dzc = dz.col(b).data();
        for (Eigen::Index i = 0; i < y.rows(); ++i) dzc[i] = yc[i] > 0.0f ? dyc[i] : 0.0f;
      }
      return;
    case Activation::kElu:
      // f' = 1 for y > 0 and y + 1 below: min(y, 0) + 1 for every y.
      dz = dy.array() * (y.array().min(0.0f) + 1.0f);
      return;
  }
}

inline std::string_view ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kElu:
      return "elu";
  }
  return "?";
}

}  // namespace sert::nn
