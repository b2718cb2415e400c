// Saving and loading network parameters as safetensors files (DESIGN.md §4: "so they load in
// PyTorch or NumPy"). Each tensor of the store is one file tensor of the same name and shape;
// files are row-major, so 2-D tensors are transposed from the store's column-major layout on
// the way out and back: a saved "q.0.weight" [128, 125] is what nn.Linear(125, 128).weight
// holds. The metadata always carries
//   format_version  kParamFormatVersion
//   shapes          JSON object name → shape, in store order
// beside the caller's entries (a config hash, the algorithm, ...), which LoadParams returns
// for the caller to check.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "sert/core/safetensors.h"
#include "sert/nn/params.h"

namespace sert::nn {

inline constexpr std::string_view kParamFormatVersion = "1";

using Metadata = std::map<std::string, std::string>;

// Writes the store's values atomically. `metadata` must not use the reserved keys above.
void SaveParams(const std::filesystem::path& path, const ParamStore& store,
                const Metadata& metadata = {});

// Loads values saved from a store of the same layout. Throws InputError naming the file on a
// format problem, a missing or wrong format_version, a missing or unexpected tensor, or a
// tensor whose dtype or shape differs (naming the tensor, the expected and the found shape).
// The store is unchanged when it throws. Returns the metadata.
Metadata LoadParams(const std::filesystem::path& path, ParamStore& store);

// The store's values (or gradients) as file tensors named `prefix` + tensor name.
void AppendParams(const ParamStore& store, bool grads, std::string_view prefix,
                  SafetensorsFile& file);

// Copies the file tensors named `prefix` + tensor name into the store's values, with the
// checks of LoadParams (other tensors of the file are ignored). `source` names the file.
void CopyParams(const SafetensorsFile& file, std::string_view prefix, std::string_view source,
                ParamStore& store);

}  // namespace sert::nn
