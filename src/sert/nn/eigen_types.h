// Matrix types shared by the nn layer (DESIGN.md §4). Every batch matrix is column-major
// [features, batch], one column per sample, so a dense layer is one GEMM: Y = W·X + b.
#pragma once

#include <Eigen/Core>

namespace sert::nn {

using Matrix = Eigen::MatrixXf;
using Vector = Eigen::VectorXf;
using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

// Inputs. A Ref binds a matrix, a Map or a block of columns without copying. An expression
// (`2 * x`, a double matrix) would be evaluated into a temporary: layers keep a pointer to
// their input until Backward, so always pass stored data.
using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXf>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXf>;

// Action masks [actions, batch]: nonzero = allowed.
using MaskMatrix = Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic>;
using ConstMaskRef = Eigen::Ref<const MaskMatrix>;

}  // namespace sert::nn
