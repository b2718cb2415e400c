// Shared fixtures of the replay tests: small worlds, random play that stages and commits like
// the training loop, and the live encodings the stored snapshots must reproduce.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "sert/core/rng.h"
#include "sert/replay/transition_store.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/world.h"

namespace sert::replay::testing {

inline std::shared_ptr<const world::World> MakeTestWorld(
    int rows, int cols, int uavs, const std::function<void(world::ScenarioConfig&)>& tweak = {}) {
  world::ScenarioConfig cfg;
  cfg.area.cell_m = 200;
  cfg.area.width_m = cols * 200.0;
  cfg.area.height_m = rows * 200.0;
  cfg.fleet.uavs = uavs;
  if (tweak) tweak(cfg);
  return world::World::Make(cfg);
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

inline std::vector<float> LiveLocal(const world::Env& env, int uav, world::ObsKind kind) {
  world::LocalScratch scratch;
  const world::LocalView v = world::MakeLocalView(env, uav, kind, scratch);
  std::vector<float> out(static_cast<size_t>(world::LocalObsSize(env.rows(), env.cols())));
  world::EncodeLocal(v, out.data());
  return out;
}

inline std::vector<float> LiveGlobal(const world::Env& env) {
  world::Pos positions[world::kMaxUavs];
  const world::GlobalView g = world::MakeGlobalView(env, positions);
  std::vector<float> out(
      static_cast<size_t>(world::GlobalObsSize(env.rows(), env.cols(), env.num_uavs())));
  world::EncodeGlobal(g, out.data());
  return out;
}

inline std::vector<float> StoredLocal(const TransitionStore& store, int64_t group, int uav) {
  std::vector<float> out(static_cast<size_t>(store.local_size()));
  store.EncodeLocal(group, uav, out.data());
  return out;
}

inline std::vector<float> StoredGlobal(const TransitionStore& store, int64_t group) {
  std::vector<float> out(static_cast<size_t>(store.global_size()));
  store.EncodeGlobal(group, out.data());
  return out;
}

// One environment step as the training loop does it: every alive UAV is staged right before it
// chooses, then Step and Commit; a finished episode is reset with the next seed. Returns the
// number of groups the commit wrote (1, or 2 with the final group).
inline int PlayStep(world::Env& env, TransitionStore& store, Rng& rng, uint64_t& next_seed) {
  if (env.done()) env.Reset(next_seed++);
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    store.Stage(env, i);
    env.Choose(i, RandomLegalMove(env, i, rng));
  }
  env.Step();
  store.Commit(env);
  return env.done() ? 2 : 1;
}

// Random play until the store holds at least `transitions` UAV-transitions.
inline void Fill(world::Env& env, TransitionStore& store, Rng& rng, uint64_t& next_seed,
                 int64_t transitions) {
  while (store.num_transitions() < transitions) PlayStep(env, store, rng, next_seed);
}

}  // namespace sert::replay::testing
