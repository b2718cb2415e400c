// Run configs from presets (see run_config.h).
#include "sert/train/run_config.h"

#include <fmt/format.h>

#include "sert/agents/learner_presets.h"
#include "sert/world/presets.h"

namespace sert::train {

RunConfig PresetRunConfig(std::string_view scenario_preset, std::string_view learner_preset) {
  const std::string source =
      fmt::format("preset {} + learner preset {}", scenario_preset, learner_preset);
  toml::table t = config::ParseToml(world::FindPreset(scenario_preset), source);
  agents::ApplyLearnerPreset(t, learner_preset);
  return config::Read<RunConfig>(t, source);
}

}  // namespace sert::train
