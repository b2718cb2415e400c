// The factory of the non-learning planners: greedy (greedy.h), boustrophedon
// (boustrophedon.h), random (random_policy.h), plan (plan_replay.h), the exact reference
// optimal (optimal.h), the exact planner on the fleet's map, optimal-online
// (optimal_online.h), and the multi-agent rollout over greedy, rollout (greedy_rollout.h). Each is
// a world::Policy driven by planners::RunEpisode like any learned policy.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sert/world/policy.h"
#include "sert/world/world.h"

namespace sert::planners {

struct PlannerOptions {
  std::string plan_file;  // the plan CSV of `plan`; must be empty for the others
};

// Known planner names, in the order help texts list them.
const std::vector<std::string>& PlannerNames();

// Whether planner `name` runs the exact search (optimal, optimal-online): its size limits
// depend on the episode, so callers solve a first episode before writing anything.
bool UsesExactSearch(std::string_view name);

// Builds planner `name` for `world`. Throws InputError for an unknown name, for `plan`
// without a plan file (or a malformed one) and for a plan file given to another planner.
std::unique_ptr<world::Policy> MakePlanner(std::string_view name, const world::World& world,
                                           const PlannerOptions& options = {});

}  // namespace sert::planners
