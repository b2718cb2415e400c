// How every command that runs a scenario gets it: exactly one of `--scenario FILE` and
// `--preset NAME`, an optional `--map FILE|NAME` (sets map.file), and repeated `--set key=value`
// overrides applied to the TOML table before it is read, so any key can be overridden and an
// unknown key is an error like any other. Later commands read a bigger config (a run config
// holding the scenario plus learner tables) from the same table with ReadConfig<T>.
#pragma once

#include <toml++/toml.h>
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "sert/core/config.h"
#include "sert/world/scenario.h"
#include "sert/world/world.h"

namespace sert::cli {

struct ScenarioArgs {
  std::string scenario_file;
  std::string preset;
  std::string map_file;
  std::vector<std::string> overrides;
};

// A map argument as given on the command line: an existing path (made absolute), else a
// sample map shipped with SERT by name (`floor_small` or `floor_small.map`, found under
// maps/ beside the binary, core/data_files.h), else the path unchanged (the loader names it).
std::string ResolveMapArgument(const std::string& arg);

// Adds --scenario, --preset, --map and --set to `cmd`.
void AddScenarioOptions(CLI::App& cmd, ScenarioArgs& args);

// The merged TOML of a run, before it is read into a schema.
struct ConfigSource {
  toml::table table;
  std::string source;    // names the text in errors: the file path or "preset NAME"
  std::string base_dir;  // where relative map paths resolve: the scenario file's folder
  std::string name;      // the scenario's name: the file's stem or the preset's name
};

// Parses the scenario file or preset, then applies --map and the --set overrides.
ConfigSource LoadConfigSource(const ScenarioArgs& args);

// Reads the table into schema T (unknown keys and bad values are InputErrors).
template <class T>
T ReadConfig(const ConfigSource& src) {
  return config::Read<T>(src.table, src.source);
}

struct LoadedScenario {
  world::ScenarioConfig config;
  std::shared_ptr<const world::World> world;
  std::string name;
};

// Builds the World of `cfg` (World::Make validates it), resolving the map against the
// source's folder.
LoadedScenario BuildScenario(const ConfigSource& src, world::ScenarioConfig cfg);

// LoadConfigSource + ReadConfig<ScenarioConfig> + BuildScenario.
LoadedScenario LoadScenario(const ScenarioArgs& args);

}  // namespace sert::cli
