// Built-in scenario presets (DESIGN.md §6; paper §5): TOML texts for the paper's settings,
// so `--preset NAME` works anywhere a scenario file does.
//   paper-small  1000 x 1000 m, 200 m cells (5 x 5), 2 UAVs, 1 random obstacle (paper §5.2)
//   paper-large  3000 x 3000 m (15 x 15), 5 UAVs, 5 random obstacles (paper §5.6)
//   paper-table2 5 x 5, 2 UAVs, 1 obstacle (map.obstacles = 1..3 for Fig. 18); UAV 2 (index
//                1) is out of contact for steps [2, 4), [6, 8) and [10, 12): early, middle
//                and late in a mission of about 13 steps (paper §5.7.2, Table 2)
//   paper-fig15  5 x 5, 3 UAVs, 1 obstacle; UAV 3 (index 2) fails after covering 3 cells,
//                UAV 2 (index 1) after covering 8 (its 3 + "five additional", paper §5.7.1)
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sert/world/scenario.h"

namespace sert::world {

struct Preset {
  std::string_view name;
  std::string_view summary;
  std::string_view toml;
};

const std::vector<Preset>& ScenarioPresets();
// The preset's TOML text; throws InputError listing the known names.
std::string_view FindPreset(std::string_view name);
// The preset's scenario, read and checked as a scenario file named "preset NAME" would be
// (no overrides; callers that apply --set keys parse FindPreset's text themselves).
ScenarioConfig PresetScenario(std::string_view name);

}  // namespace sert::world
