// Episodes under faults (DESIGN.md §2 faults, §5; paper §4.5, §5.7): the runner of
// planners/rollout.h with the two things a fault-tolerant mission adds around any Policy,
// and the fault metrics.
//   - The UGV side: a UgvHook (SERT-DQN+'s shadow, fault_tolerant_policy.h) runs after the
//     UAVs chose and before Env::Step, so the predictions it writes into the env's
//     prediction layer are broadcast at this step's exchange.
//   - The return rule: a UAV that the UGV has not heard for longer than faults.max_loss_s
//     (0: never) stops following its policy, flies the shortest path its own CDM knows back
//     to the UGV (return_path.h) and leaves the mission there (Env::Retire); the rest carry
//     on. It keeps returning even if the link comes back.
// Metrics (one row per episode, beside world::ScalarMetrics): steps_disconnected (all
// UAVs; per UAV in the base columns), predicted_cells and wrong_predictions (cells the UGV
// predicted for a lost UAV, and those the UAV did not visit in that loss window),
// uavs_returned, first_fault_step (-1: no fault), coverage_at_first_fault and
// coverage_after_faults (covered fraction when the first fault began, and what was covered
// from then on), and per UAV the networks it flew last (networks_uavI: the fleet size of
// their learner, 0 for a planner; network_slot_uavI: its slot there, -1 for a planner), so a
// row says whether the survivors switched to the bank's networks or kept the last ones, and
// loop_guard_overrides (the UAVs' moves the loop guard changed, loop_guard.h; 0 without it).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/policy.h"

namespace sert::fault {

// What the UGV's shadow predicted in an episode.
struct PredictionStats {
  int predicted_cells = 0;
  int wrong_predictions = 0;
};

// The UGV side of fault-tolerant execution.
class UgvHook {
 public:
  virtual ~UgvHook() = default;
  // After every acting UAV chose, before env.Step(). `returning[i]` marks UAVs flying home
  // under the return rule (their moves are not the policy's).
  virtual void BeforeStep(world::Env& env, const uint8_t* returning) = 0;
  // The episode's prediction counts (complete once the episode is done).
  virtual PredictionStats prediction_stats() const = 0;
};

struct FaultMetrics {
  int steps_disconnected = 0;
  int predicted_cells = 0;
  int wrong_predictions = 0;
  int uavs_returned = 0;
  int first_fault_step = -1;
  double coverage_at_first_fault = 0;
  double coverage_after_faults = 0;
  std::vector<int> networks;      // per UAV: fleet size of the networks flown last
  std::vector<int> network_slot;  // per UAV: the slot in them
  int loop_guard_overrides = 0;
};

struct FaultEpisode {
  world::EpisodeMetrics metrics;  // with the lower bound filled in
  FaultMetrics faults;
};

// One episode with env.Reset(seed) and the policy seeded as in planners::RunEpisode, so a
// run without faults reproduces planners::RunEpisode exactly. `ugv` may be null.
FaultEpisode RunFaultEpisode(world::Env& env, world::Policy& policy, UgvHook* ugv, uint64_t seed,
                             planners::TraceSink* trace = nullptr);

// Episodes k = 0.. with planners::EpisodeSeed(run_seed, k).
std::vector<FaultEpisode> RunFaultEpisodes(
    world::Env& env, world::Policy& policy, UgvHook* ugv, uint64_t run_seed, int episodes,
    planners::TraceSink* trace = nullptr,
    const std::function<void(int, const FaultEpisode&)>& on_episode = {});

// The fault columns in a fixed order.
std::vector<std::pair<std::string, double>> FaultScalars(const FaultMetrics& m);

// {name: {"mean", "std", "min", "max"}} over episodes for every fault column.
nlohmann::json SummarizeFaults(const std::vector<FaultEpisode>& episodes);

}  // namespace sert::fault
