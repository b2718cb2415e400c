// Flat parameter storage and target-network updates (see params.h).
#include "sert/nn/params.h"

#include <utility>

#include "sert/core/error.h"

namespace sert::nn {
namespace {

constexpr size_t kAlignFloats = 16;

}  // namespace

size_t ParamStore::Add(std::string name, std::vector<int64_t> shape, size_t size) {
  SERT_CHECK(!name.empty() && Find(name) == nullptr);
  const size_t offset = (Size() + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
  const auto old_size = static_cast<Eigen::Index>(Size());
  const auto new_size = static_cast<Eigen::Index>(offset + size);
  values_.conservativeResize(new_size);
  grads_.conservativeResize(new_size);
  values_.tail(new_size - old_size).setZero();
  grads_.tail(new_size - old_size).setZero();
  tensors_.push_back({std::move(name), std::move(shape), offset, size});
  return offset;
}

size_t ParamStore::AddMatrix(std::string name, int rows, int cols) {
  SERT_CHECK(rows > 0 && cols > 0);
  return Add(std::move(name), {rows, cols}, static_cast<size_t>(rows) * cols);
}

size_t ParamStore::AddVector(std::string name, int size) {
  SERT_CHECK(size > 0);
  return Add(std::move(name), {size}, static_cast<size_t>(size));
}

void ParamStore::AddGroup(std::string name, size_t begin, size_t end) {
  SERT_CHECK(!name.empty() && FindGroup(name) == nullptr);
  SERT_CHECK(begin <= end && end <= Size());
  for (const auto& g : groups_) SERT_CHECK(end <= g.begin || begin >= g.end);
  groups_.push_back({std::move(name), begin, end});
}

const TensorInfo* ParamStore::Find(std::string_view name) const {
  for (const auto& t : tensors_) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

const ParamGroup* ParamStore::FindGroup(std::string_view name) const {
  for (const auto& g : groups_) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

bool ParamStore::SameLayout(const ParamStore& other) const {
  if (Size() != other.Size() || tensors_.size() != other.tensors_.size()) return false;
  for (size_t i = 0; i < tensors_.size(); ++i) {
    const auto& a = tensors_[i];
    const auto& b = other.tensors_[i];
    if (a.name != b.name || a.shape != b.shape || a.offset != b.offset) return false;
  }
  return true;
}

void SoftUpdate(const ParamStore& online, ParamStore& target, float tau) {
  SERT_CHECK(online.SameLayout(target));
  SERT_CHECK(tau >= 0.0f && tau <= 1.0f);
  if (tau == 1.0f) {
    // (1 − τ)·target would still carry NaN/Inf of a diverged target into the copy.
    target.Values() = online.Values();
    return;
  }
  target.Values() = tau * online.Values() + (1.0f - tau) * target.Values();
}

void HardUpdate(const ParamStore& online, ParamStore& target) { SoftUpdate(online, target, 1.0f); }

void CloneStore(const ParamStore& source, ParamStore& copy) {
  SERT_CHECK(copy.Size() == 0 && copy.Tensors().empty());
  for (const auto& t : source.Tensors()) {
    if (t.shape.size() == 2) {
      copy.AddMatrix(t.name, static_cast<int>(t.shape[0]), static_cast<int>(t.shape[1]));
    } else {
      SERT_CHECK(t.shape.size() == 1);
      copy.AddVector(t.name, static_cast<int>(t.shape[0]));
    }
  }
  for (const auto& g : source.Groups()) copy.AddGroup(g.name, g.begin, g.end);
  SERT_CHECK(copy.SameLayout(source));
  HardUpdate(source, copy);
}

}  // namespace sert::nn
