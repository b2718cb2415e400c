// Parameter files (see param_io.h).
#include "sert/nn/param_io.h"

#include <nlohmann/json.hpp>
#include <vector>

#include "sert/core/error.h"

namespace sert::nn {
namespace {

constexpr std::string_view kFormatKey = "format_version";
constexpr std::string_view kShapesKey = "shapes";

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Store layout (column-major) → file layout (row-major).
std::vector<float> ToRowMajor(const TensorInfo& t, const Vector& buffer) {
  std::vector<float> out(t.size);
  const float* src = buffer.data() + t.offset;
  if (t.shape.size() == 2) {
    const auto rows = static_cast<Eigen::Index>(t.shape[0]);
    const auto cols = static_cast<Eigen::Index>(t.shape[1]);
    Eigen::Map<RowMajor>(out.data(), rows, cols) = ConstMatrixMap(src, rows, cols);
  } else {
    std::copy(src, src + t.size, out.begin());
  }
  return out;
}

void FromRowMajor(const TensorInfo& t, const std::vector<float>& values, float* dst) {
  if (t.shape.size() == 2) {
    const auto rows = static_cast<Eigen::Index>(t.shape[0]);
    const auto cols = static_cast<Eigen::Index>(t.shape[1]);
    MatrixMap(dst, rows, cols) = Eigen::Map<const RowMajor>(values.data(), rows, cols);
  } else {
    std::copy(values.begin(), values.end(), dst);
  }
}

}  // namespace

void AppendParams(const ParamStore& store, bool grads, std::string_view prefix,
                  SafetensorsFile& file) {
  const Vector& buffer = grads ? store.Grads() : store.Values();
  for (const auto& t : store.Tensors()) {
    file.tensors[std::string(prefix) + t.name] =
        SafetensorsTensor::FromF32(t.shape, ToRowMajor(t, buffer));
  }
}

void CopyParams(const SafetensorsFile& file, std::string_view prefix, std::string_view source,
                ParamStore& store) {
  // Stage everything first so that a bad tensor leaves the store as it was.
  Vector staged = store.Values();
  for (const auto& t : store.Tensors()) {
    const std::string name = std::string(prefix) + t.name;
    const auto it = file.tensors.find(name);
    if (it == file.tensors.end()) ThrowInput("'{}': tensor '{}' is missing", source, name);
    const SafetensorsTensor& found = it->second;
    if (found.dtype != DType::kF32) {
      ThrowInput("'{}': tensor '{}' has dtype {}, expected F32", source, name,
                 DTypeName(found.dtype));
    }
    if (found.shape != t.shape) {
      ThrowInput("'{}': tensor '{}' has shape {}, expected {}", source, name,
                 ShapeString(found.shape), ShapeString(t.shape));
    }
    FromRowMajor(t, found.ToF32(), staged.data() + t.offset);
  }
  store.Values() = staged;
}

void SaveParams(const std::filesystem::path& path, const ParamStore& store,
                const Metadata& metadata) {
  SafetensorsFile file;
  file.metadata = metadata;
  SERT_CHECK(!metadata.contains(std::string(kFormatKey)) &&
             !metadata.contains(std::string(kShapesKey)));
  file.metadata[std::string(kFormatKey)] = std::string(kParamFormatVersion);
  nlohmann::ordered_json shapes = nlohmann::ordered_json::object();
  for (const auto& t : store.Tensors()) shapes[t.name] = t.shape;
  file.metadata[std::string(kShapesKey)] = shapes.dump();
  AppendParams(store, /*grads=*/false, "", file);
  WriteSafetensors(path, file);
}

Metadata LoadParams(const std::filesystem::path& path, ParamStore& store) {
  const std::string source = path.string();
  SafetensorsFile file = ReadSafetensors(path);
  const auto version = file.metadata.find(std::string(kFormatKey));
  if (version == file.metadata.end()) {
    ThrowInput("'{}': no '{}' in the metadata (not a SERT parameter file?)", source, kFormatKey);
  }
  if (version->second != kParamFormatVersion) {
    ThrowInput("'{}': parameter format_version '{}', expected '{}'", source, version->second,
               kParamFormatVersion);
  }
  for (const auto& [name, tensor] : file.tensors) {
    if (store.Find(name) == nullptr) {
      ThrowInput("'{}': unexpected tensor '{}' of shape {} (the network has no such parameter)",
                 source, name, ShapeString(tensor.shape));
    }
  }
  CopyParams(file, "", source, store);
  return std::move(file.metadata);
}

}  // namespace sert::nn
