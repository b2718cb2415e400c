// The full config of a run (DESIGN.md §1, STYLE.md): the scenario tables of world/ plus
// [learner], [replay] and [train]. One schema, read once, validated, then const; the
// resolved config is saved in every run directory. Parameters of [train]:
//   episodes = 3000 (paper §5.1), seed = 0, threads = 2 (results do not depend on it),
//   checkpoint_every = 250 episodes, init_from = "" (a model.safetensors, or a run directory,
//   whose networks start this run: a curriculum, agents::Learner::InitFrom)
#pragma once

#include <cstdint>
#include <string>
#include <vector>
#include <string_view>

#include "sert/agents/learner_config.h"
#include "sert/core/config.h"
#include "sert/replay/sampler.h"
#include "sert/world/scenario.h"

namespace sert::train {

struct TrainConfig {
  int episodes = 3000;
  int64_t seed = 0;
  int threads = 2;
  int checkpoint_every = 250;
  std::string init_from;
  // Mid-mission starts (DESIGN.md §4 "Mid-mission starts"): the share of training episodes
  // that begin with part of the map already covered, as a survivor finds it after a failure
  // (paper §5.7.1), and the most of the cells to cover that such a start covers.
  double midmission_rate = 0.0;
  double midmission_max_fraction = 0.9;
  // Grids of several sizes in one run (DESIGN.md §4 "Training over sizes"): square grids of
  // these many cells a side, one drawn uniformly per episode (demonstrations included); empty:
  // the [area]'s grid.
  std::vector<int> grid_sides;

  template <class V>
  void Visit(V& v) {
    v.Field("episodes", episodes, "training episodes", config::Range{1, 1e9});
    v.Field("seed", seed, "run seed: every random choice flows from it", config::Range{0, 9.0e18});
    v.Field("threads", threads, "worker threads (results are identical for any count)",
            config::Range{1, 64});
    v.Field("checkpoint_every", checkpoint_every, "episodes between checkpoints",
            config::Range{1, 1e9});
    v.Field("init_from", init_from,
            "model file or run directory whose networks start this run (curriculum; the mixer "
            "where it fits)");
    v.Optional("midmission_rate", midmission_rate, 0.0,
               "share of training episodes that start mid-mission, part of the map covered",
               config::Range{0, 1});
    v.Optional("midmission_max_fraction", midmission_max_fraction, 0.9,
               "most of the cells to cover that a mid-mission start has covered",
               config::Range{0, 1});
    v.Optional("grid_sides", grid_sides, std::vector<int>{},
               "square grids (cells a side) that training episodes draw from, one per episode; "
               "empty: the [area]'s grid",
               config::Range{2, 255});
  }
};

struct RunConfig {
  world::ScenarioConfig scenario;
  agents::LearnerConfig learner;
  replay::ReplayConfig replay;
  TrainConfig train;

  template <class V>
  void Visit(V& v) {
    scenario.Visit(v);  // the scenario's tables sit at the top level
    v.Table("learner", learner);
    v.Table("replay", replay);
    v.Table("train", train);
  }

  // The cross-field rules of [learner] and [replay] (config::Read runs it after reading):
  // InputError naming the keys of a combination that cannot work.
  void Validate(const std::string& source) const;
};

// The run config of a built-in scenario preset (world/presets.h) with a learner preset
// (agents/learner_presets.h) filled in under it: what `sert train --preset P --learner-preset
// L` trains when no other key is given. An unknown name is an InputError.
RunConfig PresetRunConfig(std::string_view scenario_preset, std::string_view learner_preset);

// What identifies a resolved config (run.json's and the model's `config_hash`): FNV-1a of its
// TOML as 16 hex digits. The seed is part of the config, so equal hashes train equal networks.
std::string ConfigHash(const RunConfig& cfg);

}  // namespace sert::train
