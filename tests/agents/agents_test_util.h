// Shared fixtures of the learner tests: tiny worlds and learner configs, replay stores filled
// by random play exactly as the training loop fills them, a fresh temp folder per test, and
// the networks of a saved learner state rebuilt by hand (so tests can recompute targets).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sert/agents/learner.h"
#include "common/temp_dir.h"
#include "sert/core/atomic_file.h"
#include "sert/core/rng.h"
#include "sert/core/safetensors.h"
#include "sert/nn/mixers.h"
#include "sert/nn/mlp.h"
#include "sert/nn/param_io.h"
#include "sert/replay/transition_store.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/world.h"

namespace sert::agents::testing {

// An open rows x cols grid (no obstacles) with `uavs` UAVs and short episodes.
inline std::shared_ptr<const world::World> MakeTestWorld(
    int rows, int cols, int uavs, const std::function<void(world::ScenarioConfig&)>& tweak = {}) {
  world::ScenarioConfig cfg;
  cfg.area.cell_m = 200;
  cfg.area.width_m = cols * 200.0;
  cfg.area.height_m = rows * 200.0;
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = uavs;
  cfg.fleet.endurance_s = 300;                  // 30 steps of 10 s
  cfg.rewards = world::RewardPreset("shaped");  // a reward every step: targets are not all 0
  if (tweak) tweak(cfg);
  return world::World::Make(cfg);
}

// A learner small enough for many steps under the sanitizers.
inline LearnerConfig TinyConfig(const std::string& algo) {
  LearnerConfig c;
  c.algo = algo;
  c.hidden = {16, 8};
  c.mixer_hidden = 16;
  c.qmix_embed = 8;
  c.batch_size = 8;
  c.learning_starts = 16;
  c.target_update_interval = 3;
  c.tau = 0.5;
  return c;
}

inline replay::ReplayConfig TinyReplay(const std::string& sampler = "similarity") {
  replay::ReplayConfig r;
  r.sampler = sampler;
  r.capacity = 4000;
  r.candidates = 20;
  return r;
}

inline const std::vector<std::string>& AllAlgos() {
  static const std::vector<std::string> algos = {"sert-dqn", "madqn", "qmix", "vdn"};
  return algos;
}

// The observation kind of an algorithm's replay store: MADQN's own, the others' merged.
inline world::ObsKind ObsKindOf(const std::string& algo) {
  return algo == "madqn" ? world::ObsKind::kLocalOnly : world::ObsKind::kLocal;
}

// A test name for an algorithm of AllAlgos() ("sert-dqn" -> "sert_dqn"), for
// INSTANTIATE_TEST_SUITE_P.
inline std::string AlgoTestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& c : n) {
    if (c == '-') c = '_';
  }
  return n;
}

inline world::Move RandomLegalMove(const world::Env& env, int uav, Rng& rng) {
  const uint8_t mask = env.LegalMask(uav);
  world::Move legal[world::kNumMoves];
  int n = 0;
  for (world::Move m : world::kAllMoves) {
    if ((mask >> static_cast<int>(m)) & 1) legal[n++] = m;
  }
  return legal[rng.UniformInt(static_cast<uint32_t>(n))];
}

// One environment step as the training loop takes it (stage, choose in index order, step,
// commit); a finished episode is reset with the next seed first.
inline void PlayStep(world::Env& env, replay::TransitionStore& store, Rng& rng,
                     uint64_t& next_seed) {
  if (env.done()) env.Reset(next_seed++);
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    store.Stage(env, i);
    env.Choose(i, RandomLegalMove(env, i, rng));
  }
  env.Step();
  store.Commit(env);
}

// Random play into `store` until it holds `transitions` UAV-transitions; `env` is left in a
// running episode (the similarity sampler reads the UAVs' current states from it).
inline void Fill(world::Env& env, replay::TransitionStore& store, int64_t transitions,
                 uint64_t seed) {
  Rng rng(seed);
  uint64_t next_seed = seed * 1000 + 1;
  env.Reset(next_seed++);
  while (store.num_transitions() < transitions) PlayStep(env, store, rng, next_seed);
  if (env.done()) env.Reset(next_seed++);
}

// A world, an env and a filled store of the learner's observation kind.
struct Playground {
  Playground(int rows, int cols, int uavs, world::ObsKind kind, int64_t transitions = 200,
             uint64_t seed = 5, const std::function<void(world::ScenarioConfig&)>& tweak = {},
             world::ObsSpec frame = {})
      : world(MakeTestWorld(rows, cols, uavs, tweak)),
        env(world),
        store(rows, cols, uavs, 4000, kind, frame) {
    Fill(env, store, transitions, seed);
  }
  std::shared_ptr<const world::World> world;
  world::Env env;
  replay::TransitionStore store;
};

using testutil::TempDir;

inline std::string Slurp(const std::string& path) { return ReadFile(path); }

// One network of a saved learner file rebuilt by hand: "uav<i>." (online) or "uav<i>.target."
// (target) tensors into an Mlp of the learner's layout.
struct HandMlp {
  HandMlp(const SafetensorsFile& file, const std::string& path, int uav, bool target,
          std::vector<int> sizes)
      : store(std::make_unique<nn::ParamStore>()),
        mlp(*store, "uav" + std::to_string(uav), std::move(sizes), 64, 1) {
    const std::string prefix = "uav" + std::to_string(uav) + "." + (target ? "target." : "");
    nn::CopyParams(file, prefix, path, *store);
  }
  // Q(x, ·) of one encoded state.
  std::array<float, 4> Q(const std::vector<float>& x) {
    const nn::ConstMatrixMap in(x.data(), static_cast<Eigen::Index>(x.size()), 1);
    const auto out = mlp.Forward(in);
    return {out(0, 0), out(1, 0), out(2, 0), out(3, 0)};
  }
  std::unique_ptr<nn::ParamStore> store;
  nn::Mlp mlp;
};

inline std::vector<int> PrimarySizes(const LearnerConfig& cfg, int rows, int cols) {
  std::vector<int> sizes = {world::LocalObsSize(rows, cols, cfg.Frame())};
  sizes.insert(sizes.end(), cfg.hidden.begin(), cfg.hidden.end());
  sizes.push_back(world::kNumMoves);
  return sizes;
}

inline std::vector<float> LiveLocal(const world::Env& env, int uav, world::ObsKind kind) {
  world::LocalScratch scratch;
  const world::LocalView v = world::MakeLocalView(env, uav, kind, scratch);
  std::vector<float> out(static_cast<size_t>(world::LocalObsSize(env.rows(), env.cols())));
  world::EncodeLocal(v, out.data());
  return out;
}

inline std::vector<float> StoredLocal(const replay::TransitionStore& store, int64_t group,
                                      int uav) {
  std::vector<float> out(static_cast<size_t>(store.local_size()));
  store.EncodeLocal(group, uav, out.data());
  return out;
}

inline std::vector<float> StoredGlobal(const replay::TransitionStore& store, int64_t group) {
  std::vector<float> out(static_cast<size_t>(store.global_size()));
  store.EncodeGlobal(group, out.data());
  return out;
}

// max over the legal moves in `mask` of q.
inline float MaskedMax(const std::array<float, 4>& q, uint8_t mask) {
  float best = 0;
  bool any = false;
  for (int a = 0; a < 4; ++a) {
    if (((mask >> a) & 1) == 0) continue;
    if (!any || q[static_cast<size_t>(a)] > best) best = q[static_cast<size_t>(a)];
    any = true;
  }
  EXPECT_TRUE(any);
  return best;
}

}  // namespace sert::agents::testing
