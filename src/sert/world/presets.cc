// Scenario presets (see presets.h).
#include "sert/world/presets.h"

#include <string>

#include "sert/core/config.h"
#include "sert/core/error.h"

namespace sert::world {

const std::vector<Preset>& ScenarioPresets() {
  static const std::vector<Preset> kPresets = {
      {"paper-small", "1000 x 1000 m, 200 m cells, 2 UAVs, 1 random obstacle (paper 5.2)",
       R"(
[area]
width_m = 1000
height_m = 1000
cell_m = 200
[map]
obstacles = 1
[fleet]
uavs = 2
)"},
      {"paper-large", "3000 x 3000 m, 200 m cells, 5 UAVs, 5 random obstacles (paper 5.6)",
       R"(
[area]
width_m = 3000
height_m = 3000
cell_m = 200
[map]
obstacles = 5
[fleet]
uavs = 5
)"},
      {"paper-table2",
       "5 x 5, 2 UAVs, 1 obstacle; UAV 2 loses the link three times (paper 5.7.2, Table 2)",
       R"(
[area]
width_m = 1000
height_m = 1000
cell_m = 200
[map]
obstacles = 1
[fleet]
uavs = 2
[[faults.comm_loss]]
uav = 1
start_step = 2
end_step = 4
[[faults.comm_loss]]
uav = 1
start_step = 6
end_step = 8
[[faults.comm_loss]]
uav = 1
start_step = 10
end_step = 12
)"},
      {"paper-fig15",
       "5 x 5, 3 UAVs, 1 obstacle; UAV 3 fails after 3 cells, UAV 2 after 5 more (paper 5.7.1)",
       R"(
[area]
width_m = 1000
height_m = 1000
cell_m = 200
[map]
obstacles = 1
[fleet]
uavs = 3
[[faults.failure]]
uav = 2
after_cells = 3
[[faults.failure]]
uav = 1
after_cells = 8
)"},
  };
  return kPresets;
}

std::string_view FindPreset(std::string_view name) {
  std::string known;
  for (const auto& p : ScenarioPresets()) {
    if (p.name == name) return p.toml;
    known += (known.empty() ? "" : ", ") + std::string(p.name);
  }
  ThrowInput("unknown preset '{}' (known presets: {})", name, known);
}

ScenarioConfig PresetScenario(std::string_view name) {
  const std::string source = "preset " + std::string(name);
  return config::Read<ScenarioConfig>(config::ParseToml(FindPreset(name), source), source);
}

}  // namespace sert::world
