// Parameters of a network (DESIGN.md §4): every tensor lives in ONE contiguous float buffer,
// with a gradient buffer of the same layout, so that Adam, gradient clipping, the soft target
// update `target = τ·online + (1−τ)·target` (paper §4.1.4; τ = 1 is a hard copy) and saving
// are single loops over flat vectors.
//
// Tensors are registered at build time with a name and a shape; 2-D tensors are stored
// column-major (Eigen's layout). Offsets are aligned to 16 floats (a cache line) so that
// every weight column starts aligned; the padding holds zeros and never gets a gradient.
// Parameter groups are named offset ranges; Adam gives each group its own learning rate.
//
// Layers keep offsets, not pointers: Add() may grow (and move) the buffers, and a Map made
// from an offset is free.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "sert/nn/eigen_types.h"

namespace sert::nn {

struct TensorInfo {
  std::string name;
  std::vector<int64_t> shape;  // [n] or [rows, cols]
  size_t offset = 0;           // in floats
  size_t size = 0;             // number of floats
};

struct ParamGroup {
  std::string name;
  size_t begin = 0;  // offsets [begin, end) in floats
  size_t end = 0;
};

class ParamStore {
 public:
  ParamStore() = default;
  // A network refers to its store by address; copies would silently detach it.
  ParamStore(const ParamStore&) = delete;
  ParamStore& operator=(const ParamStore&) = delete;

  // Registers a zero-initialised tensor; returns its offset. Names are unique.
  size_t AddMatrix(std::string name, int rows, int cols);
  size_t AddVector(std::string name, int size);

  // Names the offset range [begin, end) (from Size() before and after registering the
  // group's tensors). Groups do not overlap.
  void AddGroup(std::string name, size_t begin, size_t end);

  size_t Size() const { return static_cast<size_t>(values_.size()); }
  const std::vector<TensorInfo>& Tensors() const { return tensors_; }
  const std::vector<ParamGroup>& Groups() const { return groups_; }
  const TensorInfo* Find(std::string_view name) const;
  const ParamGroup* FindGroup(std::string_view name) const;

  Vector& Values() { return values_; }
  const Vector& Values() const { return values_; }
  Vector& Grads() { return grads_; }
  const Vector& Grads() const { return grads_; }

  MatrixMap ValueMatrix(size_t offset, int rows, int cols) {
    return {values_.data() + offset, rows, cols};
  }
  ConstMatrixMap ValueMatrix(size_t offset, int rows, int cols) const {
    return {values_.data() + offset, rows, cols};
  }
  MatrixMap GradMatrix(size_t offset, int rows, int cols) {
    return {grads_.data() + offset, rows, cols};
  }
  VectorMap ValueVector(size_t offset, int size) { return {values_.data() + offset, size}; }
  ConstVectorMap ValueVector(size_t offset, int size) const {
    return {values_.data() + offset, size};
  }
  VectorMap GradVector(size_t offset, int size) { return {grads_.data() + offset, size}; }

  void ZeroGrad() { grads_.setZero(); }

  // Same tensors (names, shapes, offsets): the condition for target updates and loading.
  bool SameLayout(const ParamStore& other) const;

 private:
  size_t Add(std::string name, std::vector<int64_t> shape, size_t size);

  std::vector<TensorInfo> tensors_;
  std::vector<ParamGroup> groups_;
  Vector values_;
  Vector grads_;
};

// target = tau·online + (1 − tau)·target over the flat buffers; tau in [0, 1], and tau = 1
// copies exactly. The stores must have the same layout.
void SoftUpdate(const ParamStore& online, ParamStore& target, float tau);
void HardUpdate(const ParamStore& online, ParamStore& target);
// Registers `source`'s tensors and groups in the empty store `copy`, in the same order (so the
// layouts are the same), and copies their values: a store of its own for a copy of a network's
// weights that no network reads (agents/policy_average.h).
void CloneStore(const ParamStore& source, ParamStore& copy);

}  // namespace sert::nn
