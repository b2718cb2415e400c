// Scenario loading for the Python module (see scenario_source.h).
#include "scenario_source.h"

#include <filesystem>

#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/run_config.h"
#include "sert/world/presets.h"

namespace sert::py {

namespace fs = std::filesystem;

namespace {

Scenario Build(const toml::table& table, const std::string& source, const std::string& base_dir,
               const std::string& name, bool run_config) {
  Scenario out;
  out.config = run_config ? config::Read<train::RunConfig>(table, source).scenario
                          : config::Read<world::ScenarioConfig>(table, source);
  world::ValidateScenario(out.config);
  out.world = world::World::Make(out.config, base_dir);
  out.name = name;
  out.base_dir = base_dir;
  return out;
}

}  // namespace

Scenario LoadScenario(const std::string& preset, const std::string& scenario_file,
                      const std::vector<std::string>& overrides) {
  if (preset.empty() == scenario_file.empty()) {
    ThrowInput("give exactly one of scenario (a TOML file) and preset (a name)");
  }
  toml::table table;
  std::string source;
  std::string base_dir;
  std::string name;
  if (!scenario_file.empty()) {
    table = config::ParseTomlFile(scenario_file);
    source = scenario_file;
    base_dir = fs::path(scenario_file).parent_path().string();
    name = fs::path(scenario_file).stem().string();
  } else {
    source = "preset " + preset;
    table = config::ParseToml(world::FindPreset(preset), source);
    name = preset;
  }
  for (const std::string& o : overrides) config::ApplyOverride(table, o);
  return Build(table, source, base_dir, name, false);
}

Scenario LoadRunScenario(const std::string& run_dir, const std::vector<std::string>& overrides) {
  train::RunScenarioTable run = train::ReadRunScenarioTable(run_dir);
  for (const std::string& o : overrides) config::ApplyOverride(run.table, o);
  return Build(run.table, run.path, "", fs::path(run_dir).filename().string(), true);
}

}  // namespace sert::py
