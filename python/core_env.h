// One coverage world stepped from Python: the C++ side of sert.parallel_env.
// CoreEnv owns a world::Env and the observation options, seeds episodes as `sert simulate`
// does (episode k after seed(S) resets with planners::EpisodeSeed(S, k), so a Python episode
// replays the CLI's episode k), encodes observations, masks and the global state into
// caller-owned buffers (no allocation per step), and validates a joint action before it
// touches the env, so a bad action leaves the step untouched (a masked move is bad only in
// strict mode; otherwise it is flown as the world's blocked move). Decision is a copy of the env in
// its decision phase: planner_actions and policy_actions choose the UAVs in index order on it,
// so UAV i sees the targets of UAVs j < i exactly as the CLI's runner shows them.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/policy.h"

namespace sert::py {

// The observation a learner sees: the frame (observation.h) and the kind (local, or MADQN's
// local-only).
struct ObsOptions {
  world::ObsSpec spec;
  world::ObsKind kind = world::ObsKind::kLocal;
};

// frame "absolute" | "egocentric" | "window", kind "local" | "local-only" (InputError naming
// the value otherwise).
ObsOptions ParseObsOptions(const std::string& frame, const std::string& kind, int window_radius,
                           int coarse_block, int coarse_radius, bool idle_input);
std::string FrameName(world::ObsFrame frame);

int ObsSize(const world::World& world, const ObsOptions& obs);

// Writes UAV `uav`'s observation in env's current decision phase (zeros for a UAV that is
// not alive).
void EncodeObservation(const world::Env& env, int uav, const ObsOptions& obs,
                       world::LocalScratch& scratch, float* out);
// The moves a policy with learner.safe_moves chooses among (world::SafeMoves), 0 when not alive.
uint8_t SafeMask(const world::Env& env, int uav, world::ObsKind kind);

// Checks a joint action (N entries, one per UAV slot; entries of UAVs that are not alive are
// ignored) without changing `env`: InputError naming the UAV, the value and the legal moves,
// and env `env_index` of a VectorEnv when >= 0. Allocates nothing unless it throws.
void CheckJointAction(const world::Env& env, const int32_t* actions, int env_index = -1);

class Decision {
 public:
  explicit Decision(const world::Env& env) : env_(env) {}
  int num_uavs() const { return env_.num_uavs(); }
  bool alive(int uav) const;
  void Observe(int uav, const ObsOptions& obs, float* out);
  uint8_t LegalMask(int uav) const;
  uint8_t PolicyMask(int uav, bool safe_moves, world::ObsKind kind) const;
  void Choose(int uav, int action);
  const world::Env& env() const { return env_; }

 private:
  world::Env env_;
  world::LocalScratch scratch_;
};

class CoreEnv {
 public:
  CoreEnv(std::shared_ptr<const world::World> world, ObsOptions obs, uint64_t seed);

  // The next Reset starts episode 0 of `seed`'s stream.
  void Seed(uint64_t seed);
  // Resets with the next episode's seed; attached planners begin the episode.
  void Reset();
  bool started() const { return started_; }
  uint64_t run_seed() const { return run_seed_; }
  uint64_t episode_seed() const { return episode_seed_; }
  int episode() const { return episode_ - 1; }  // index of the current episode

  int num_uavs() const { return env_.num_uavs(); }
  int obs_size() const { return obs_size_; }
  int state_size() const;
  const ObsOptions& obs() const { return obs_; }
  const world::Env& env() const { return env_; }

  void ObserveAll(float* out);     // [N, obs_size]
  void Masks(uint8_t* out) const;  // [N, 4] legal moves, zeros for UAVs not alive
  void State(float* out) const;    // the UGV's global state (observation.h)
  // Cell codes [rows, cols]: 0 uncovered, 1 covered, 2 obstacle (ground truth), 3 the UGV's
  // cell, 10 + i UAV i (alive).
  void CellCodes(uint8_t* out) const;

  // Chooses every alive UAV in index order, then steps; planners attached see EndStep.
  // InputError (env unchanged) for an action outside 0..3, before reset or after the episode
  // ended, and, when `strict`, for a masked move; otherwise a masked move is flown as a
  // blocked move (world::Env::ChooseUnmasked).
  void Step(const int32_t* actions, bool strict = true);

  // The joint action planner `name` chooses in the current decision phase (N entries, -1 for
  // UAVs not alive). The planner is built at the first call and begins every episode after.
  void PlannerActions(const std::string& name, int32_t* out);

 private:
  void CheckLive(const char* what) const;

  std::shared_ptr<const world::World> world_;
  ObsOptions obs_;
  int obs_size_ = 0;
  world::Env env_;
  world::LocalScratch scratch_;
  uint64_t run_seed_ = 0;
  uint64_t episode_seed_ = 0;
  int episode_ = 0;
  bool started_ = false;
  std::map<std::string, std::unique_ptr<world::Policy>> planners_;
};

}  // namespace sert::py
