// Built-in scenario presets (DESIGN.md §6; paper §5): TOML texts for the paper's settings,
// so `--preset NAME` works anywhere a scenario file does.
//   paper-small  1000 x 1000 m, 200 m cells (5 x 5), 2 UAVs, 1 random obstacle (paper §5.2)
//   paper-large  3000 x 3000 m (15 x 15), 5 UAVs, 5 random obstacles (paper §5.6)
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sert::world {

struct Preset {
  std::string_view name;
  std::string_view summary;
  std::string_view toml;
};

const std::vector<Preset>& ScenarioPresets();
// The preset's TOML text; throws InputError listing the known names.
std::string_view FindPreset(std::string_view name);

}  // namespace sert::world
