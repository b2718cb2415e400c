// Shared fixtures of the fault tests: open grids built in code with fixed starts and fault
// schedules, small learners with fixed random weights, and a temp folder per process.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "common/temp_dir.h"
#include "sert/agents/learner.h"
#include "sert/world/env.h"
#include "sert/world/world.h"

namespace sert::fault::testing {

inline world::Pos P(int row, int col) {
  return {static_cast<int16_t>(row), static_cast<int16_t>(col)};
}

// An open rows x cols grid of 200 m cells, no obstacles, fixed starts.
inline world::ScenarioConfig OpenScenario(int rows, int cols,
                                          std::vector<std::array<int, 2>> starts) {
  world::ScenarioConfig cfg;
  cfg.area.cell_m = 200;
  cfg.area.width_m = cols * 200.0;
  cfg.area.height_m = rows * 200.0;
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = static_cast<int>(starts.size());
  cfg.fleet.starts = std::move(starts);
  return cfg;
}

inline agents::LearnerConfig SmallLearner(const std::string& algo = "sert-dqn") {
  agents::LearnerConfig c;
  c.algo = algo;
  c.hidden = {16, 8};
  c.mixer_hidden = 16;
  return c;
}

// A learner with the fixed random initial weights of `seed`.
inline std::shared_ptr<agents::Learner> FixedLearner(const world::World& w, uint64_t seed,
                                                     const std::string& algo = "sert-dqn") {
  return agents::MakeLearner(SmallLearner(algo), replay::ReplayConfig{}, w, seed, 1);
}

using testutil::ProcessTempDir;

}  // namespace sert::fault::testing
