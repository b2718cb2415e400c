// Shared helpers of the world tests: scenarios built in code from ASCII maps with fixed starts,
// short names for the moves, and a random legal-action driver for the property tests.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/temp_dir.h"
#include "sert/core/atomic_file.h"
#include "sert/core/config.h"
#include "sert/core/rng.h"
#include "sert/world/env.h"
#include "sert/world/presets.h"
#include "sert/world/scenario.h"
#include "sert/world/world.h"

namespace sert::world::test {

inline constexpr Move kU = Move::kUp;
inline constexpr Move kD = Move::kDown;
inline constexpr Move kL = Move::kLeft;
inline constexpr Move kR = Move::kRight;

inline constexpr uint8_t kBitUp = 1u << 0;
inline constexpr uint8_t kBitDown = 1u << 1;
inline constexpr uint8_t kBitLeft = 1u << 2;
inline constexpr uint8_t kBitRight = 1u << 3;

inline constexpr uint8_t kFree = static_cast<uint8_t>(Cell::kUncovered);
inline constexpr uint8_t kCov = static_cast<uint8_t>(Cell::kCovered);
inline constexpr uint8_t kObs = static_cast<uint8_t>(Cell::kObstacle);

inline Pos P(int row, int col) { return {static_cast<int16_t>(row), static_cast<int16_t>(col)}; }

using testutil::ProcessTempDir;

// Writes `text` to a new file under ProcessTempDir() and returns its path.
inline std::string WriteTemp(std::string_view stem, std::string_view text) {
  static int counter = 0;
  const auto path = ProcessTempDir() / fmt::format("{}_{}.txt", stem, counter++);
  WriteFileAtomic(path, text);
  return path.string();
}

// A scenario on the ASCII map `ascii` (rows separated by '\n') with fixed starts, no random
// obstacles and the default rules (paper rewards, 200 m cells, 20 m/s, 1800 s).
inline ScenarioConfig AsciiScenario(std::string_view ascii,
                                    std::vector<std::array<int, 2>> starts) {
  ScenarioConfig cfg;
  cfg.map.file = WriteTemp("map", ascii);
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = static_cast<int>(starts.size());
  cfg.fleet.starts = std::move(starts);
  return cfg;
}

inline Env MakeEnv(const ScenarioConfig& cfg, uint64_t seed = 1) {
  Env env(World::Make(cfg));
  env.Reset(seed);
  return env;
}

inline ScenarioConfig PresetConfig(std::string_view name) { return PresetScenario(name); }

// Steps with `joint` (one move per UAV; entries of failed UAVs are ignored).
inline float StepJoint(Env& env, std::vector<Move> joint) {
  return env.Step(std::span<const Move>(joint.data(), joint.size()));
}

// A uniformly random legal move of `uav`.
inline Move RandomLegal(const Env& env, int uav, Rng& rng) {
  const uint8_t mask = env.LegalMask(uav);
  Move legal[kNumMoves];
  int count = 0;
  for (Move m : kAllMoves) {
    if ((mask & (1u << static_cast<int>(m))) != 0) legal[count++] = m;
  }
  return legal[rng.UniformInt(static_cast<uint32_t>(count))];
}

// CDM cell of UAV `uav` at (row, col).
inline uint8_t CdmAt(const Env& env, int uav, int row, int col) {
  return env.cdm(uav)[row * env.cols() + col];
}
inline uint8_t SelfCdmAt(const Env& env, int uav, int row, int col) {
  return env.self_cdm(uav)[row * env.cols() + col];
}
inline uint8_t UgvCdmAt(const Env& env, int row, int col) {
  return env.ugv_cdm()[row * env.cols() + col];
}

// The CDM of `uav` as rows of characters: '.' uncovered, 'c' covered, '#' obstacle.
inline std::string CdmString(const uint8_t* cdm, int rows, int cols) {
  std::string out;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const uint8_t v = cdm[r * cols + c];
      out += v == kCov ? 'c' : (v == kObs ? '#' : '.');
    }
    out += '\n';
  }
  return out;
}

}  // namespace sert::world::test
