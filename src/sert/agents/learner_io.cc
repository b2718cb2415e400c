// Save/load helpers of the learner family (see learner_io.h).
#include "sert/agents/learner_io.h"

#include <fmt/format.h>

#include <charconv>
#include <vector>

#include "sert/agents/primary_networks.h"
#include "sert/core/error.h"
#include "sert/nn/param_io.h"
#include "sert/world/observation.h"

namespace sert::agents {

void AddShapeMetadata(const LearnerShape& shape, SafetensorsFile& file) {
  file.metadata["format_version"] = std::string(nn::kParamFormatVersion);
  file.metadata["learner_algo"] = shape.algo;
  file.metadata["uavs"] = std::to_string(shape.uavs);
  file.metadata["rows"] = std::to_string(shape.rows);
  file.metadata["cols"] = std::to_string(shape.cols);
  // Written only where it is set, so files of per-UAV networks read as before.
  if (shape.shared) file.metadata.insert_or_assign("shared_network", std::string("1"));
  if (shape.shared && !shape.uav_id)
    file.metadata.insert_or_assign("uav_id_input", std::string("0"));
  if (shape.state_blocks > 0) {
    file.metadata.insert_or_assign("mixer_state", std::string("summary"));
    file.metadata.insert_or_assign("state_blocks", std::to_string(shape.state_blocks));
  }
  if (shape.mixer_per_uav) file.metadata.insert_or_assign("mixer_per_uav", std::string("1"));
  if (shape.idle_input) file.metadata.insert_or_assign("idle_input", std::string("1"));
  if (shape.move_prior != 0) {
    file.metadata.insert_or_assign("move_prior", fmt::format("{}", shape.move_prior));
  }
}

namespace {

// Metadata `key` of `file` must read `want`.
void CheckMeta(const SafetensorsFile& file, const std::string& path, const char* key,
               const std::string& want) {
  const std::string got = Meta(file, key, path);
  if (got != want) {
    ThrowInput("{}: the file has {} = {}, this learner needs {}", path, key, got, want);
  }
}

// The file's networks are shared (or per-UAV) as the learner's are; returns whether shared.
bool CheckShared(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path) {
  const auto it = file.metadata.find("shared_network");
  const bool shared = it != file.metadata.end() && it->second == "1";
  if (shared != shape.shared) {
    ThrowInput("{}: the file holds {} primary networks, this learner has {}", path,
               shared ? "one shared" : "per-UAV", shape.shared ? "one shared" : "per-UAV");
  }
  return shared;
}

// A shared network's input holds the UAV one-hot as the learner's does (files without the key:
// it does); returns whether it does.
bool CheckUavId(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path) {
  if (!shape.shared) return false;
  const auto it = file.metadata.find("uav_id_input");
  const bool id = it == file.metadata.end() || it->second != "0";
  if (id != shape.uav_id) {
    ThrowInput(
        "{}: the file's shared network {} the UAV index as input, this learner's {} "
        "(learner.uav_id_input = {})",
        path, id ? "takes" : "does not take", shape.uav_id ? "does" : "does not",
        shape.uav_id ? "true" : "false");
  }
  return id;
}

// A flag written only where it is set: whether metadata `key` is present, which must read "1".
bool MetaFlag(const SafetensorsFile& file, const char* key, const std::string& path) {
  const auto it = file.metadata.find(key);
  if (it == file.metadata.end()) return false;
  if (it->second != "1") {
    ThrowInput("{}: metadata '{}' = '{}' is not '1'", path, key, it->second.substr(0, 40));
  }
  return true;
}

// The file's networks read the idle input where the learner's do (files without the key:
// they do not).
void CheckIdle(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path) {
  const bool idle = MetaFlag(file, "idle_input", path);
  if (idle != shape.idle_input) {
    ThrowInput(
        "{}: the file's networks {} the idle input, this learner's {} "
        "(learner.idle_input = {})",
        path, idle ? "read" : "do not read", shape.idle_input ? "do" : "do not",
        shape.idle_input ? "true" : "false");
  }
}

// The file's networks were trained with the learner's move prior (files without the key: none).
void CheckMovePrior(const LearnerShape& shape, const SafetensorsFile& file,
                    const std::string& path) {
  const auto it = file.metadata.find("move_prior");
  const std::string got = it == file.metadata.end() ? "0" : it->second;
  const std::string want = fmt::format("{}", shape.move_prior);
  if (got != want) {
    ThrowInput(
        "{}: the file's networks were trained with learner.move_prior = {}, this "
        "learner's is {}",
        path, got.substr(0, 40), want);
  }
}

// The file's mixers read the state the learner's do, and weigh the UAVs as its do.
void CheckState(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path) {
  const bool per_uav = MixerPerUav(file, path);
  if (per_uav != shape.mixer_per_uav) {
    ThrowInput("{}: the file's mixer gives {}, this learner's {} (learner.mixer_per_uav = {})",
               path,
               per_uav ? "each UAV's weight from its own slot" : "the fleet's weights at once",
               shape.mixer_per_uav ? "each UAV's from its own slot" : "the fleet's at once",
               shape.mixer_per_uav ? "true" : "false");
  }
  const int blocks = MixerStateBlocks(file, path);
  if (blocks == shape.state_blocks) return;
  auto name = [](int b) {
    return b == 0 ? std::string("the grid (learner.mixer_state = \"grid\")")
                  : fmt::format(
                        "a summary of {0} x {0} blocks (learner.mixer_state = "
                        "\"summary\", state_blocks = {0})",
                        b);
  };
  ThrowInput("{}: the file's mixer reads {}, this learner's reads {}", path, name(blocks),
             name(shape.state_blocks));
}

}  // namespace

int MixerStateBlocks(const SafetensorsFile& file, const std::string& path) {
  const auto it = file.metadata.find("mixer_state");
  if (it == file.metadata.end()) return 0;
  if (it->second != "summary") {
    ThrowInput("{}: metadata 'mixer_state' = '{}' is not 'summary'", path, it->second);
  }
  return static_cast<int>(MetaInt(file, "state_blocks", path, 1, world::kMaxStateBlocks));
}

bool MixerPerUav(const SafetensorsFile& file, const std::string& path) {
  if (!MetaFlag(file, "mixer_per_uav", path)) return false;
  if (MixerStateBlocks(file, path) == 0) {
    ThrowInput("{}: metadata 'mixer_per_uav' needs mixer_state 'summary'", path);
  }
  return true;
}

bool MixerFits(const SafetensorsFile& file, int rows, int cols, int uavs) {
  auto meta = [&](const char* key) {
    const auto it = file.metadata.find(key);
    return it == file.metadata.end() ? std::string() : it->second;
  };
  const bool summary = meta("mixer_state") == "summary";
  if (summary && meta("mixer_per_uav") == "1") return true;
  if (meta("uavs") != std::to_string(uavs)) return false;
  if (summary) return true;
  return meta("rows") == std::to_string(rows) && meta("cols") == std::to_string(cols);
}

void CheckShapeMetadata(const LearnerShape& shape, const SafetensorsFile& file,
                        const std::string& path) {
  CheckMeta(file, path, "format_version", std::string(nn::kParamFormatVersion));
  CheckMeta(file, path, "learner_algo", shape.algo);
  CheckMeta(file, path, "uavs", std::to_string(shape.uavs));
  CheckMeta(file, path, "rows", std::to_string(shape.rows));
  CheckMeta(file, path, "cols", std::to_string(shape.cols));
  CheckShared(shape, file, path);
  CheckUavId(shape, file, path);
  CheckIdle(shape, file, path);
  CheckMovePrior(shape, file, path);
  CheckState(shape, file, path);
}

bool CheckModelFits(const LearnerShape& shape, const SafetensorsFile& file, const std::string& path,
                    bool size_free_grid) {
  CheckMeta(file, path, "format_version", std::string(nn::kParamFormatVersion));
  CheckMeta(file, path, "learner_algo", shape.algo);
  const bool shared = CheckShared(shape, file, path);
  CheckUavId(shape, file, path);
  CheckIdle(shape, file, path);
  CheckMovePrior(shape, file, path);
  CheckState(shape, file, path);
  const int64_t uavs = MetaInt(file, "uavs", path, 1, 1 << 20);
  const int64_t rows = MetaInt(file, "rows", path, 1, 1 << 20);
  const int64_t cols = MetaInt(file, "cols", path, 1, 1 << 20);
  const bool same_grid = rows == shape.rows && cols == shape.cols;
  const bool same_fleet = uavs == shape.uavs;
  if (!same_grid && !size_free_grid) {
    ThrowInput(
        "{}: trained on {} x {} cells; its observation covers the whole grid, so it flies only "
        "{} x {} (this scenario: {} x {}; the window observation flies any grid)",
        path, rows, cols, rows, cols, shape.rows, shape.cols);
  }
  if (!same_fleet && !shared) {
    ThrowInput(
        "{}: trained with {} per-UAV networks, so it flies only {} UAVs (this scenario: {}; "
        "one network shared by the UAVs flies any fleet up to {}, or any fleet without the UAV "
        "index as input)",
        path, uavs, uavs, shape.uavs, kSharedNetworkSlots);
  }
  return MixerFits(file, shape.rows, shape.cols, shape.uavs);
}

std::string Meta(const SafetensorsFile& file, const std::string& key, const std::string& path) {
  auto it = file.metadata.find(key);
  if (it == file.metadata.end()) ThrowInput("{}: metadata key '{}' is missing", path, key);
  return it->second;
}

int64_t MetaInt(const SafetensorsFile& file, const std::string& key, const std::string& path,
                int64_t lo, int64_t hi) {
  const std::string text = Meta(file, key, path);
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    ThrowInput("{}: metadata '{}' = '{}' is not an integer in [{}, {}]", path, key,
               text.substr(0, 40), lo, hi);
  }
  return v;
}

std::string RngString(const Rng& rng) {
  const auto s = rng.State();
  return fmt::format("{:016x}{:016x}{:016x}{:016x}", s[0], s[1], s[2], s[3]);
}

std::array<uint64_t, 4> ParseRng(const std::string& text, const std::string& path) {
  std::array<uint64_t, 4> s{};
  bool ok = text.size() == 64;
  for (size_t k = 0; ok && k < 4; ++k) {
    const char* b = text.data() + 16 * k;
    const auto [end, ec] = std::from_chars(b, b + 16, s[k], 16);
    ok = ec == std::errc() && end == b + 16;
  }
  if (!ok) ThrowInput("{}: malformed RNG state '{}'", path, text.substr(0, 80));
  if ((s[0] | s[1] | s[2] | s[3]) == 0) {
    ThrowInput("{}: RNG state is all zero (a xoshiro generator never leaves it)", path);
  }
  return s;
}

void AppendAdam(const nn::Adam& adam, const std::string& prefix, SafetensorsFile& file) {
  const auto& m = adam.FirstMoment();
  const auto& v = adam.SecondMoment();
  file.tensors[prefix + "m"] = SafetensorsTensor::FromF32(
      {m.size()}, std::span<const float>(m.data(), static_cast<size_t>(m.size())));
  file.tensors[prefix + "v"] = SafetensorsTensor::FromF32(
      {v.size()}, std::span<const float>(v.data(), static_cast<size_t>(v.size())));
  file.metadata[prefix + "step"] = std::to_string(adam.StepCount());
}

void LoadAdam(const SafetensorsFile& file, const std::string& prefix, const std::string& path,
              nn::Adam& adam) {
  auto get = [&](const std::string& name) {
    auto it = file.tensors.find(name);
    if (it == file.tensors.end() || it->second.dtype != DType::kF32 ||
        it->second.NumElements() != adam.FirstMoment().size()) {
      ThrowInput("{}: optimiser tensor '{}' is missing or has the wrong size", path, name);
    }
    const std::vector<float> values = it->second.ToF32();
    return nn::Vector(
        Eigen::Map<const nn::Vector>(values.data(), static_cast<Eigen::Index>(values.size())));
  };
  const nn::Vector m = get(prefix + "m");
  const nn::Vector v = get(prefix + "v");
  adam.SetState(MetaInt(file, prefix + "step", path, 0, int64_t{1} << 62), m, v);
}

}  // namespace sert::agents
