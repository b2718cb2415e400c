// Planner factory (see planner.h).
#include "sert/planners/planner.h"

#include "sert/core/error.h"
#include "sert/planners/boustrophedon.h"
#include "sert/planners/greedy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/optimal.h"
#include "sert/planners/optimal_online.h"
#include "sert/planners/plan_replay.h"
#include "sert/planners/random_policy.h"

namespace sert::planners {

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> kNames = {"greedy",  "boustrophedon",  "random",
                                                  "plan",    "optimal",        "optimal-online",
                                                  "rollout", "rollout-latency"};
  return kNames;
}

bool UsesExactSearch(std::string_view name) {
  return name == "optimal" || name == "optimal-online";
}

std::unique_ptr<world::Policy> MakePlanner(std::string_view name, const world::World& world,
                                           const PlannerOptions& options) {
  if (name == "plan") {
    if (options.plan_file.empty()) ThrowInput("planner 'plan' needs a plan file (--plan FILE)");
    return std::make_unique<PlanPolicy>(PlanPolicy::Load(options.plan_file, world.num_uavs()));
  }
  if (!options.plan_file.empty()) {
    ThrowInput("a plan file ({}) is only read by planner 'plan', not '{}'", options.plan_file,
               name);
  }
  if (name == "greedy") return std::make_unique<GreedyPolicy>();
  if (name == "boustrophedon") return std::make_unique<BoustrophedonPolicy>();
  if (name == "random") return std::make_unique<RandomPolicy>();
  if (name == "optimal") return std::make_unique<OptimalPolicy>();
  if (name == "optimal-online") return std::make_unique<OnlineOptimalPolicy>();
  if (name == "rollout") return std::make_unique<GreedyRolloutPolicy>();
  if (name == "rollout-latency") {
    return std::make_unique<GreedyRolloutPolicy>(GreedyRolloutPolicy::Objective::kLatency);
  }
  std::string known;
  for (const auto& n : PlannerNames()) known += (known.empty() ? "" : ", ") + n;
  ThrowInput("unknown planner '{}' (known planners: {})", name, known);
}

}  // namespace sert::planners
