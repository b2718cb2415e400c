// Shared fixtures of the training-loop tests: a tiny run config (4x4 open grid, 2 UAVs, small
// networks, short episodes), quiet training options and a fresh temp folder per test.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "common/temp_dir.h"
#include "sert/core/atomic_file.h"
#include "sert/replay/transition_store.h"
#include "sert/train/run_config.h"
#include "sert/train/trainer.h"

namespace sert::train::testing {

inline RunConfig TinyRun(const std::string& algo = "sert-dqn") {
  RunConfig c;
  c.scenario.area.cell_m = 200;
  c.scenario.area.width_m = 800;
  c.scenario.area.height_m = 800;
  c.scenario.map.obstacles = 1;
  c.scenario.fleet.uavs = 2;
  c.scenario.fleet.endurance_s = 250;  // 25 steps
  c.learner.algo = algo;
  c.learner.hidden = {16, 8};
  c.learner.mixer_hidden = 16;
  c.learner.qmix_embed = 8;
  c.learner.batch_size = 8;
  c.learner.learning_starts = 16;
  c.learner.target_update_interval = 5;
  c.learner.tau = 0.5;
  c.learner.epsilon_steps = 100;
  c.replay.capacity = 4000;
  c.replay.candidates = 20;
  c.train.episodes = 6;
  c.train.seed = 3;
  c.train.threads = 2;
  c.train.checkpoint_every = 2;
  return c;
}

using testutil::TempDir;

// Training options without the progress line, stopping after `stop_after` episodes (0: none).
inline TrainOptions Quiet(int stop_after = 0) {
  TrainOptions o;
  o.progress = false;
  o.stop_after = stop_after;
  return o;
}

inline std::string Slurp(const std::filesystem::path& p) { return ReadFile(p); }

// Loads the replay of `run`'s last checkpoint into `store` (made as the run makes its own).
inline void LoadCheckpointReplay(const std::string& run, replay::TransitionStore& store) {
  const std::string bytes = Slurp(std::filesystem::path(run) / "checkpoint" / "replay.bin");
  store.Load(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "replay.bin");
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

inline std::vector<std::string> Split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

}  // namespace sert::train::testing
