// Small helpers that several test files of one suite use. Each suite compiles as one
// translation unit (sert_unity in CMakeLists.txt), so a helper has one definition here rather
// than a copy in every file's anonymous namespace.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "sert/core/error.h"
#include "sert/world/scenario.h"
#include "sert/world/types.h"

namespace sert::testutil {

// A grid position from ints.
inline world::Pos P(int r, int c) { return {static_cast<int16_t>(r), static_cast<int16_t>(c)}; }

// The message of the InputError that `f` throws, or "(no InputError)".
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// An open square grid of `side` cells of 200 m with `uavs` UAVs, no random obstacles, and an
// endurance of `endurance_s`.
inline world::ScenarioConfig SquareGrid(int side, int uavs, double endurance_s) {
  world::ScenarioConfig cfg;
  cfg.area.cell_m = 200;
  cfg.area.width_m = side * 200.0;
  cfg.area.height_m = side * 200.0;
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = uavs;
  cfg.fleet.endurance_s = endurance_s;
  return cfg;
}

// The same with a fresh layout of `generator` per episode at `density` (map_generators.h).
inline world::ScenarioConfig GeneratedGrid(const std::string& generator, int side, int uavs,
                                           double density, double endurance_s) {
  world::ScenarioConfig cfg = SquareGrid(side, uavs, endurance_s);
  cfg.map.generator = generator;
  cfg.map.generator_density = density;
  return cfg;
}

}  // namespace sert::testutil
