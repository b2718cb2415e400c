// Checkpoint and model validation (see checkpoint_check.h).
#include "sert/train/checkpoint_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "sert/core/atomic_file.h"
#include "sert/core/checksum.h"
#include "sert/core/error.h"
#include "sert/core/text.h"

namespace sert::train {

namespace fs = std::filesystem;

namespace {

// Counters far beyond any run (2^62) but safe to add to.
constexpr int64_t kMaxCounter = int64_t{1} << 62;

const std::set<std::string>& LoopKeys() {
  static const std::set<std::string> keys = {"episode", "env_steps",    "act_rng",
                                             "wall_s",  "setup_wall_s", "recent_success",
                                             "curve",   "files",        "checksum"};
  return keys;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

int64_t GetInteger(const nlohmann::json& j, const char* key, int64_t lo, int64_t hi,
                   const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end())
    ThrowInput("{}: malformed checkpoint loop state: '{}' is missing", source, key);
  if (!it->is_number_integer() ||
      (it->is_number_unsigned() && it->get<uint64_t>() > static_cast<uint64_t>(hi)) ||
      it->get<int64_t>() < lo || it->get<int64_t>() > hi) {
    ThrowInput("{}: checkpoint loop state {} = {} is not an integer in [{}, {}]", source, key,
               Printable(it->dump()), lo, hi);
  }
  return it->get<int64_t>();
}

// The checksum of loop.json: CRC-32 of the canonical dump (sorted keys) without "checksum".
std::string LoopChecksum(nlohmann::json j) {
  j.erase("checksum");
  return Crc32Hex(Crc32(j.dump()));
}

void CheckCurve(const CheckpointLoop& loop, const CheckpointLimits& limits,
                const std::string& source) {
  const std::string& curve = loop.curve;
  if (curve.compare(0, limits.curve_header.size(), limits.curve_header) != 0) {
    ThrowInput("{}: the checkpoint's learning curve does not start with the header '{}'", source,
               Printable(limits.curve_header));
  }
  size_t pos = limits.curve_header.size();
  int line = 0;
  int success_line = loop.episode - static_cast<int>(loop.recent_success.size());
  while (pos < curve.size()) {
    const size_t end = curve.find('\n', pos);
    if (end == std::string::npos) {
      ThrowInput("{}: the checkpoint's learning curve ends inside line {} (cut short)", source,
                 line + 2);
    }
    const std::string_view row(curve.data() + pos, end - pos);
    const size_t comma = row.find(',');
    const std::string prefix = std::to_string(line);
    if (line >= loop.episode || comma == std::string::npos || row.substr(0, comma) != prefix) {
      ThrowInput(
          "{}: the checkpoint's learning curve line {} is '{}', expected the row of episode {} of "
          "{} (extra or missing lines)",
          source, line + 2, Printable(row), line, loop.episode);
    }
    // The success column (the 6th) of the last 100 rows is recent_success.
    if (line >= success_line) {
      size_t c = 0;
      for (int k = 0; k < 5 && c != std::string_view::npos; ++k) c = row.find(',', c + 1);
      const std::string_view field =
          c == std::string_view::npos ? std::string_view() : row.substr(c + 1, 1);
      const int want = loop.recent_success[static_cast<size_t>(line - success_line)];
      if (field != std::to_string(want)) {
        ThrowInput("{}: the checkpoint's learning curve line {} disagrees with recent_success",
                   source, line + 2);
      }
    }
    ++line;
    pos = end + 1;
  }
  if (line != loop.episode) {
    ThrowInput(
        "{}: the checkpoint's learning curve has {} episode rows, the loop state says {} "
        "episodes (cut short)",
        source, line, loop.episode);
  }
}

void CheckFinite(const SafetensorsFile& file, const std::string& source, const char* what) {
  for (const auto& [name, tensor] : file.tensors) {
    if (tensor.dtype != DType::kF32) continue;
    const std::vector<float> values = tensor.ToF32();
    const auto bad =
        std::find_if(values.begin(), values.end(), [](float v) { return !std::isfinite(v); });
    if (bad != values.end()) {
      ThrowInput(
          "{}: {} tensor '{}' holds {} at index {} (a network with non-finite weights "
          "is not usable)",
          source, what, Printable(name), *bad, bad - values.begin());
    }
  }
}

}  // namespace

void WarnNoChecksums(const std::string& source) {
  const std::string line = fmt::format(
      "sert: warning: {} carries no checksums (written by SERT 0.1?): its layout and values are "
      "checked, but a flipped bit in it cannot be detected\n",
      Printable(source));
  std::fwrite(line.data(), 1, line.size(), stderr);
}

std::string FormatLoopJson(const CheckpointLoop& loop,
                           const std::vector<std::pair<std::string, std::string_view>>& files) {
  nlohmann::json j;
  j["episode"] = loop.episode;
  j["env_steps"] = loop.env_steps;
  j["act_rng"] = loop.act_rng;
  j["wall_s"] = loop.wall_s;
  j["setup_wall_s"] = loop.setup_wall_s;
  j["recent_success"] = loop.recent_success;
  j["curve"] = loop.curve;
  nlohmann::json sums = nlohmann::json::object();
  for (const auto& [name, bytes] : files) sums[name] = Crc32Hex(Crc32(bytes));
  j["files"] = sums;
  j["checksum"] = LoopChecksum(j);
  return j.dump();
}

CheckpointLoop ParseLoopJson(std::string_view text, const std::string& source, const fs::path& dir,
                             const CheckpointLimits& limits) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ThrowInput("{}: malformed checkpoint loop state: {}", source, Printable(e.what()));
  }
  if (!j.is_object()) ThrowInput("{}: malformed checkpoint loop state: not a JSON object", source);
  for (const auto& [key, value] : j.items()) {
    if (LoopKeys().count(key) == 0) {
      ThrowInput("{}: checkpoint loop state has unknown key '{}'", source, Printable(key));
    }
  }
  if (j.contains("checksum")) {
    if (!j["checksum"].is_string() || j["checksum"].get<std::string>() != LoopChecksum(j)) {
      ThrowInput(
          "{}: the loop state fails its checksum (CRC-32 {}, the file says {}): the file "
          "is corrupt or was edited",
          source, LoopChecksum(j), Printable(j["checksum"].dump()));
    }
  }
  CheckpointLoop loop;
  loop.episode = static_cast<int>(GetInteger(j, "episode", 1, limits.episodes, source));
  loop.env_steps =
      GetInteger(j, "env_steps", loop.episode,
                 static_cast<int64_t>(loop.episode) * limits.max_episode_steps, source);
  const auto rng = j.find("act_rng");
  if (rng == j.end() || !rng->is_array() || rng->size() != 4 ||
      !std::all_of(rng->begin(), rng->end(),
                   [](const auto& w) { return w.is_number_unsigned(); })) {
    ThrowInput("{}: checkpoint loop state act_rng is not 4 unsigned 64-bit words", source);
  }
  for (size_t k = 0; k < 4; ++k) loop.act_rng[k] = (*rng)[k].template get<uint64_t>();
  if ((loop.act_rng[0] | loop.act_rng[1] | loop.act_rng[2] | loop.act_rng[3]) == 0) {
    ThrowInput(
        "{}: checkpoint loop state act_rng is the all-zero RNG state, which xoshiro256** "
        "never leaves (corrupt file)",
        source);
  }
  const auto wall = j.find("wall_s");
  if (wall == j.end() || !wall->is_number() || !std::isfinite(wall->get<double>()) ||
      wall->get<double>() < 0) {
    ThrowInput("{}: checkpoint loop state wall_s is not a finite number >= 0", source);
  }
  loop.wall_s = wall->get<double>();
  // Checkpoints written before setup_wall_s was recorded lack it.
  const auto setup = j.find("setup_wall_s");
  if (setup != j.end()) {
    if (!setup->is_number() || !std::isfinite(setup->get<double>()) || setup->get<double>() < 0 ||
        setup->get<double>() > loop.wall_s) {
      ThrowInput("{}: checkpoint loop state setup_wall_s is not a finite number in [0, wall_s]",
                 source);
    }
    loop.setup_wall_s = setup->get<double>();
  }
  const auto recent = j.find("recent_success");
  const size_t want_recent = static_cast<size_t>(std::min(loop.episode, 100));
  if (recent == j.end() || !recent->is_array() || recent->size() != want_recent) {
    ThrowInput("{}: checkpoint loop state recent_success must list the last {} episodes", source,
               want_recent);
  }
  for (const auto& s : *recent) {
    if (!s.is_number_integer() || (s.get<int64_t>() != 0 && s.get<int64_t>() != 1)) {
      ThrowInput("{}: checkpoint loop state recent_success holds {}, expected 0 or 1", source,
                 Printable(s.dump()));
    }
    loop.recent_success.push_back(s.get<int>());
  }
  const auto curve = j.find("curve");
  if (curve == j.end() || !curve->is_string()) {
    ThrowInput("{}: checkpoint loop state has no learning curve string", source);
  }
  loop.curve = curve->get<std::string>();
  CheckCurve(loop, limits, source);

  const auto files = j.find("files");
  if (files == j.end()) {
    WarnNoChecksums(source);
  } else {
    if (!files->is_object())
      ThrowInput("{}: checkpoint loop state 'files' is not an object", source);
    for (const auto& [name, crc] : files->items()) {
      if (name.find('/') != std::string::npos || name.empty() || name[0] == '.' ||
          !crc.is_string()) {
        ThrowInput("{}: checkpoint loop state 'files' names '{}' (expected a file beside it)",
                   source, Printable(name));
      }
      const std::string got = Crc32Hex(Crc32(ReadFile(dir / name)));
      if (got != crc.get<std::string>()) {
        ThrowInput("{}: fails its checksum (CRC-32 {}, {} says {}): the checkpoint is corrupt",
                   (dir / name).string(), got, source, Printable(crc.get<std::string>()));
      }
    }
  }
  return loop;
}

long long LastCurveTrainSteps(std::string_view curve) {
  while (!curve.empty() && curve.back() == '\n') curve.remove_suffix(1);
  const size_t nl = curve.rfind('\n');
  if (nl == std::string_view::npos) return -1;
  const std::string_view last = curve.substr(nl + 1);
  const size_t comma = last.rfind(',');
  if (comma == std::string_view::npos) return -1;
  try {
    return ParseInteger(last.substr(comma + 1), 0, kMaxCounter, "train_steps");
  } catch (const InputError&) {
    return -1;
  }
}

long long CheckLearnerState(const SafetensorsFile& file, const std::string& source,
                            long long curve_train_steps) {
  if (!file.checksummed) WarnNoChecksums(source);
  long long train_steps = -1;
  for (const auto& [key, value] : file.metadata) {
    const std::string what = fmt::format("{}: metadata {}", source, Printable(key));
    if (key == "train_steps") {
      train_steps = ParseInteger(value, 0, kMaxCounter, what);
    } else if (EndsWith(key, "rng")) {
      ParseRngState(value, what);
    } else if (EndsWith(key, "step")) {
      // Adam's step count: a bias correction with a negative or huge count is meaningless.
      ParseInteger(value, 0, kMaxCounter, what);
    }
  }
  if (train_steps < 0) ThrowInput("{}: metadata key 'train_steps' is missing", source);
  if (curve_train_steps >= 0 && train_steps != curve_train_steps) {
    ThrowInput(
        "{}: metadata train_steps = {} but the checkpoint's learning curve ends at {} "
        "(files of two checkpoints?)",
        source, train_steps, curve_train_steps);
  }
  CheckFinite(file, source, "learner state");
  return train_steps;
}

void CheckModel(const SafetensorsFile& file, const std::string& source) {
  if (!file.checksummed) WarnNoChecksums(source);
  CheckFinite(file, source, "model");
}

}  // namespace sert::train
