// The base config of the experiments (see base_config.h).
#include "sert/experiments/base_config.h"

#include "sert/core/config.h"

namespace sert::experiments {

train::RunConfig BaseRunConfig() {
  train::RunConfig c;  // every default of the schemas is the paper's (DESIGN.md §4)
  c.scenario.area.width_m = 1000;
  c.scenario.area.height_m = 1000;
  c.scenario.area.cell_m = 200;
  c.scenario.map.obstacles = 1;
  c.scenario.fleet.uavs = 2;
  c.scenario.rewards.preset = "paper";
  c.learner.algo = "sert-dqn";
  c.replay.sampler = "similarity";
  c.train.threads = 1;
  c.train.checkpoint_every = 100;
  return c;
}

train::RunConfig ResolveRunConfig(const std::vector<std::string>& overrides,
                                  const std::string& source) {
  toml::table table = config::ParseToml(config::ToToml(BaseRunConfig()), source);
  for (const std::string& o : overrides) config::ApplyOverride(table, o);
  return config::Read<train::RunConfig>(table, source);
}

}  // namespace sert::experiments
