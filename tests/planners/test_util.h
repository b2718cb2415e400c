// Helpers of the planner tests: worlds from presets, map texts and shared maps.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "sert/planners/coordination.h"
#include "sert/planners/grid_search.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/policy.h"
#include "sert/world/presets.h"
#include "sert/world/scenario.h"
#include "sert/world/world.h"

namespace sert::planners::test {

inline world::ScenarioConfig PresetConfig(const std::string& name) {
  return world::PresetScenario(name);
}

// A file with `text` in a fresh folder of the test's own.
inline std::string WriteTempFile(const std::string& name, const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("sert_planners_" + std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

inline std::string SharedMap(const std::string& name) {
  // (A path join: GCC 12 at -O1 warns falsely, -Warray-bounds, on literal + string + string.)
  return (std::filesystem::path(SERT_MAPS_DIR) / name).string();
}

// A scenario on `map_file` with no random obstacles and no faults; the endurance is long
// enough for any planner that makes progress.
inline world::ScenarioConfig MapScenario(const std::string& map_file, int uavs) {
  world::ScenarioConfig cfg;
  cfg.map.file = map_file;
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = uavs;
  cfg.fleet.endurance_s = 1e7;
  return cfg;
}

// A world on the ASCII map `text` (U marks the starts), written to a file `name` of the test's
// own, with no random obstacles and no faults (MapScenario).
inline std::shared_ptr<const world::World> TextMapWorld(const std::string& name,
                                                        const std::string& text, int uavs = 1,
                                                        bool mask_known_obstacles = false) {
  world::ScenarioConfig cfg = MapScenario(WriteTempFile(name, text), uavs);
  cfg.rules.mask_known_obstacles = mask_known_obstacles;
  return world::World::Make(cfg);
}

// Whether every free cell of `map` is reachable from every other.
inline bool Connected(const world::GridMap& map) {
  for (int k = 0; k < map.size(); ++k) {
    if (map.BlockedAt(k)) continue;
    GridBfs bfs(map.rows(), map.cols());
    bfs.Run(map.At(k), FreeCells(map));
    return bfs.num_reached() == map.CountFree();
  }
  return true;
}

// A random-obstacle scenario on an open area of rows x cols cells, without faults.
inline world::ScenarioConfig RandomScenario(int rows, int cols, int obstacles, int uavs) {
  world::ScenarioConfig cfg;
  cfg.area.width_m = 200.0 * cols;
  cfg.area.height_m = 200.0 * rows;
  cfg.map.obstacles = obstacles;
  cfg.fleet.uavs = uavs;
  cfg.fleet.endurance_s = 1e5;
  return cfg;
}

// Runs `episodes` episodes of `policy` on `cfg` and expects full coverage in every episode
// whose map is connected (random obstacles can cut the map; those episodes are off the
// subject). The world draws no trapped starts (world/start_layout.h), so none is skipped for
// them. Returns the number of episodes checked.
inline int ExpectCoverageOnConnectedMaps(world::Policy& policy, const world::ScenarioConfig& cfg,
                                         int episodes, uint64_t run_seed) {
  world::Env env(world::World::Make(cfg));
  int checked = 0;
  for (int k = 0; k < episodes; ++k) {
    const EpisodeMetrics m = RunEpisode(env, policy, EpisodeSeed(run_seed, k));
    if (!Connected(env.truth())) continue;
    ++checked;
    EXPECT_TRUE(m.success) << policy.Name() << " episode " << k << ": covered " << m.covered_cells
                           << " of " << m.cells_to_cover << " in " << m.steps << " steps on\n"
                           << env.truth().ToAscii();
    if (!m.success) break;
  }
  return checked;
}

}  // namespace sert::planners::test
