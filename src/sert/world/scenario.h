// The scenario config (DESIGN.md §2; paper §3.1, §5.1): area and cells, map and obstacles,
// fleet, rules, communication, rewards and fault schedules. Defaults live here, as member
// initialisers, and nowhere else; `Validate` checks the cross-field rules once, after which
// the config is const. Parameters (TOML key = default):
//   [area]   width_m = 1000, height_m = 1000, cell_m = 200, cell_from_camera = false,
//            altitude_m = 100, camera_half_angle_deg = 45
//   [map]    file = "", obstacles = 1, redraw_obstacles = true
//   [fleet]  uavs = 2, starts = [], speed_mps = 20, endurance_s = 1800, sense_radius = 1
//   [rules]  mask_known_obstacles = false, finish_on_edge = true
//   [comms]  ugv_cell = [] (grid centre), ugv_path = [], ugv_range_m = 0 (unlimited),
//            peer_range_m = 0 (off)
//   [rewards] preset = "paper" and the table (see RewardConfig)
//   [faults] [[faults.comm_loss]], [[faults.failure]], random rates, max_loss_s = 0 (never)
#pragma once

#include <array>
#include <string>
#include <type_traits>
#include <vector>

#include "sert/core/config.h"
#include "sert/world/map_generators.h"

namespace sert::world {

using config::Range;

struct AreaConfig {
  double width_m = 1000;              // target area width (paper §5.1: 1000 m)
  double height_m = 1000;             // target area height
  double cell_m = 200;                // cell side (paper §5.1: 200 m)
  bool cell_from_camera = false;      // derive cell_m = sqrt(2) * altitude * tan(half angle)
  double altitude_m = 100;            // flight height H (paper §3.1)
  double camera_half_angle_deg = 45;  // aerial photography angle phi

  template <class V>
  void Visit(V& v) {
    v.Field("width_m", width_m, "target area width in metres", Range{1, 1e8});
    v.Field("height_m", height_m, "target area height in metres", Range{1, 1e8});
    v.Field("cell_m", cell_m, "cell side in metres", Range{1e-3, 1e8});
    v.Field("cell_from_camera", cell_from_camera, "derive the cell from the camera footprint");
    v.Field("altitude_m", altitude_m, "flight altitude in metres", Range{1e-3, 1e6});
    v.Field("camera_half_angle_deg", camera_half_angle_deg, "camera half angle in degrees",
            Range{0.1, 89.9});
  }
};

struct MapConfig {
  std::string file;              // MovingAI .map or ASCII grid; empty: open area of [area]
  int obstacles = 1;             // random single-cell obstacles added per episode
  bool redraw_obstacles = true;  // new random obstacles every episode (paper §5.2)
  // A fresh layout per episode of a family (map_generators.h): none | rooms | offices |
  // shelves | blocks | caves | crops (a window of map.file) | mixed, on the [area]'s grid.
  std::string generator = "none";
  double generator_density = 0.2;  // the share of blocked cells a generator aims at

  template <class V>
  void Visit(V& v) {
    v.Field("file", file, "map file (MovingAI .map or ASCII); empty: open area");
    v.Field("obstacles", obstacles, "random single-cell obstacles", Range{0, 1e6});
    v.Field("redraw_obstacles", redraw_obstacles, "draw new random obstacles each episode");
    // Optional: listed in a config.toml only when set, so published configs keep their hash.
    v.OptionalChoice("generator", generator, "none",
                     "a fresh layout per episode: none, rooms, offices, shelves, blocks, caves, "
                     "crops (a window of map.file), mixed (one of the others but crops, per "
                     "layout)",
                     kMapGeneratorNames);
    v.Optional("generator_density", generator_density, 0.2,
               "the share of blocked cells the layout generator aims at", Range{0, 0.35});
  }
};

struct FleetConfig {
  int uavs = 2;                            // fleet size N
  std::vector<std::array<int, 2>> starts;  // [row, col] per UAV; empty: random each episode
  double speed_mps = 20;                   // paper §5.1
  double endurance_s = 1800;               // 30 min (paper §5.1)
  int sense_radius = 1;                    // Chebyshev radius of obstacle sensing
  // 0: every UAV flies. Else each episode flies a number of the UAVs drawn uniformly from
  // [fly_min, uavs], a uniformly drawn subset; the others stay grounded: absent for the whole
  // episode (they cover, sense and show nothing), so that one run trains with fleets of
  // every size up to N (faults.h).
  int fly_min = 0;

  template <class V>
  void Visit(V& v) {
    v.Field("uavs", uavs, "number of UAVs", Range{1, 64});
    v.Field("starts", starts, "start cells [row, col] per UAV; empty: random", Range{0, 4095});
    v.Field("speed_mps", speed_mps, "flight speed in m/s", Range{1e-3, 1e5});
    v.Field("endurance_s", endurance_s, "flight endurance in seconds", Range{1e-3, 1e9});
    v.Field("sense_radius", sense_radius, "obstacle sensing radius in cells", Range{0, 64});
    v.Optional("fly_min", fly_min, 0,
               "fewest UAVs flying per episode, a random fleet of fly_min..uavs each episode "
               "(the rest grounded); 0: all fly",
               Range{0, 64});
  }
};

struct RulesConfig {
  bool mask_known_obstacles = false;  // also mask moves into known obstacles
  bool finish_on_edge = true;         // fly to the nearest edge cell after coverage

  template <class V>
  void Visit(V& v) {
    v.Field("mask_known_obstacles", mask_known_obstacles, "mask moves into known obstacles");
    v.Field("finish_on_edge", finish_on_edge, "end each UAV's mission on an edge cell");
  }
};

struct CommsConfig {
  std::vector<int> ugv_cell;                 // [row, col]; empty: grid centre
  std::vector<std::array<int, 2>> ugv_path;  // UGV waypoints, one per step; empty: static
  double ugv_range_m = 0;                    // 0: the whole area (paper §5.1)
  double peer_range_m = 0;                   // 0: no direct UAV-UAV exchange

  template <class V>
  void Visit(V& v) {
    v.Field("ugv_cell", ugv_cell, "UGV cell [row, col]; empty: grid centre", Range{0, 4095});
    v.Field("ugv_path", ugv_path, "UGV path, one cell per step", Range{0, 4095});
    v.Field("ugv_range_m", ugv_range_m, "UAV-UGV radio range in metres; 0: unlimited",
            Range{0, 1e9});
    v.Field("peer_range_m", peer_range_m, "UAV-UAV radio range in metres; 0: off", Range{0, 1e9});
  }
};

struct RewardConfig;
// Returns the table of a named preset ("paper" or "shaped").
RewardConfig RewardPreset(const std::string& name);

// The reward table (paper §3.2.3, signs restored in DESIGN.md §2). `_last` applies at the
// last step of an episode (k = K_f). A named preset supplies the table's defaults, so
// `preset = "shaped"` alone selects the shaped table; values that differ from the preset
// need `preset = "custom"` (ValidateScenario).
struct RewardConfig {
  std::string preset = "paper";  // paper | shaped | custom
  double new_cell = 0.0;
  double new_cell_last = 1.0;
  double overlap = -0.5;
  double overlap_last = -0.9;
  double collision = -1.5;
  double collision_last = -1.5;
  double step = 0.0;  // added to every UAV's reward every step

  template <class V>
  void Visit(V& v) {
    v.Choice("preset", preset, "reward preset", {"paper", "shaped", "custom"});
    if constexpr (std::is_same_v<V, config::Reader>) {
      if (preset != "custom") *this = RewardPreset(preset);
    }
    v.Field("new_cell", new_cell, "entering an uncovered cell");
    v.Field("new_cell_last", new_cell_last, "entering an uncovered cell at k = K_f");
    v.Field("overlap", overlap, "entering an already covered cell");
    v.Field("overlap_last", overlap_last, "entering a covered cell at k = K_f");
    v.Field("collision", collision, "blocked move (obstacle or UAV)");
    v.Field("collision_last", collision_last, "blocked move at k = K_f");
    v.Field("step", step, "added every step to each UAV");
  }
};

struct CommLossWindow {
  int uav = 0;
  int start_step = 0;  // first step without link
  int end_step = 0;    // first step with link again

  template <class V>
  void Visit(V& v) {
    v.Field("uav", uav, "UAV index", Range{0, 7});
    v.Field("start_step", start_step, "first disconnected step", Range{0, 1e9});
    v.Field("end_step", end_step, "first step connected again", Range{0, 1e9});
  }
};

struct FailureSpec {
  int uav = 0;
  int at_step = -1;      // fails before acting at this step; -1: unused
  int after_cells = -1;  // fails once it has newly covered this many cells; -1: unused

  template <class V>
  void Visit(V& v) {
    v.Field("uav", uav, "UAV index", Range{0, 7});
    v.Field("at_step", at_step, "step at which the UAV fails (-1: unused)", Range{-1, 1e9});
    v.Field("after_cells", after_cells, "fail after newly covering this many cells (-1: unused)",
            Range{-1, 1e9});
  }
};

struct FaultConfig {
  std::vector<CommLossWindow> comm_loss;
  std::vector<FailureSpec> failure;
  double random_comm_loss_rate = 0;  // per UAV and step: probability a loss window starts
  int random_comm_loss_min_steps = 1;
  int random_comm_loss_max_steps = 5;
  double random_failure_rate = 0;  // per UAV and step: probability of failing
  double max_loss_s = 0;           // a UAV lost longer than this flies back to the UGV; 0: never

  template <class V>
  void Visit(V& v) {
    v.TableArray("comm_loss", comm_loss, "scripted comm-loss windows");
    v.TableArray("failure", failure, "scripted UAV failures");
    v.Field("random_comm_loss_rate", random_comm_loss_rate,
            "probability per UAV and step that a loss window starts", Range{0, 1});
    v.Field("random_comm_loss_min_steps", random_comm_loss_min_steps,
            "shortest random loss window in steps", Range{1, 1e6});
    v.Field("random_comm_loss_max_steps", random_comm_loss_max_steps,
            "longest random loss window in steps", Range{1, 1e6});
    v.Field("random_failure_rate", random_failure_rate, "probability per UAV and step of a failure",
            Range{0, 1});
    v.Field("max_loss_s", max_loss_s,
            "seconds of comm loss after which a UAV returns to the UGV (0: never)", Range{0, 1e9});
  }
  bool Any() const {
    return !comm_loss.empty() || !failure.empty() || random_comm_loss_rate > 0 ||
           random_failure_rate > 0;
  }
};

struct ScenarioConfig {
  AreaConfig area;
  MapConfig map;
  FleetConfig fleet;
  RulesConfig rules;
  CommsConfig comms;
  RewardConfig rewards;
  FaultConfig faults;

  template <class V>
  void Visit(V& v) {
    v.Table("area", area);
    v.Table("map", map);
    v.Table("fleet", fleet);
    v.Table("rules", rules);
    v.Table("comms", comms);
    v.Table("rewards", rewards);
    v.Table("faults", faults);
  }
};

// Cross-field checks that do not need the map (preset consistency, fault specs against the
// fleet size, random-window bounds). Throws InputError naming the key. World::Make runs it
// first: every scenario is checked once, where its config becomes a world.
void ValidateScenario(const ScenarioConfig& cfg);

}  // namespace sert::world
