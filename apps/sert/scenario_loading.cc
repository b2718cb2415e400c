// Scenario loading shared by the commands (see scenario_loading.h).
#include "scenario_loading.h"

#include <filesystem>

#include "sert/core/data_files.h"
#include "sert/core/error.h"
#include "sert/world/presets.h"

namespace sert::cli {

std::string ResolveMapArgument(const std::string& arg) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(arg, ec)) return fs::absolute(arg).lexically_normal().string();
  if (!arg.empty() && fs::path(arg).parent_path().empty()) {
    for (const std::string& name : {arg, arg + ".map"}) {
      if (auto found = FindDataFile("maps/" + name)) return *found;
    }
  }
  return arg;
}

void AddScenarioOptions(CLI::App& cmd, ScenarioArgs& args) {
  auto* scenario =
      cmd.add_option("--scenario", args.scenario_file, "scenario TOML file")->type_name("FILE");
  std::string presets;
  for (const auto& p : world::ScenarioPresets()) {
    presets += (presets.empty() ? "" : ", ") + std::string(p.name);
  }
  auto* preset =
      cmd.add_option("--preset", args.preset, "built-in scenario: " + presets)->type_name("NAME");
  scenario->excludes(preset);
  cmd.add_option("--map", args.map_file,
                 "map file (MovingAI .map or ASCII) or the name of a sample map (floor_small); "
                 "sets map.file")
      ->type_name("FILE|NAME");
  cmd.add_option("--set", args.overrides,
                 "override a config key, e.g. --set fleet.uavs=3 (repeatable)")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

ConfigSource LoadConfigSource(const ScenarioArgs& args) {
  namespace fs = std::filesystem;
  const bool has_file = !args.scenario_file.empty();
  const bool has_preset = !args.preset.empty();
  if (has_file == has_preset) {
    ThrowInput("give exactly one of --scenario FILE and --preset NAME");
  }
  ConfigSource src;
  if (has_file) {
    src.table = config::ParseTomlFile(args.scenario_file);
    src.source = args.scenario_file;
    src.base_dir = fs::path(args.scenario_file).parent_path().string();
    src.name = fs::path(args.scenario_file).stem().string();
  } else {
    src.source = "preset " + args.preset;
    src.table = config::ParseToml(world::FindPreset(args.preset), src.source);
    src.name = args.preset;
  }
  if (!args.map_file.empty()) {
    // A path given on the command line is relative to the working folder.
    const std::string path = ResolveMapArgument(args.map_file);
    toml::node* map = src.table.get("map");
    if (map == nullptr) {
      src.table.insert("map", toml::table{});
      map = src.table.get("map");
    }
    if (!map->is_table()) ThrowInput("{}: 'map' must be a table to take --map", src.source);
    map->as_table()->insert_or_assign("file", path);
  }
  for (const std::string& o : args.overrides) config::ApplyOverride(src.table, o);
  return src;
}

LoadedScenario BuildScenario(const ConfigSource& src, world::ScenarioConfig cfg) {
  LoadedScenario out;
  out.world = world::World::Make(cfg, src.base_dir);
  out.config = std::move(cfg);
  out.name = src.name;
  return out;
}

LoadedScenario LoadScenario(const ScenarioArgs& args) {
  const ConfigSource src = LoadConfigSource(args);
  return BuildScenario(src, ReadConfig<world::ScenarioConfig>(src));
}

}  // namespace sert::cli
