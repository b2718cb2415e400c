// The evaluation policy of a trained run (DESIGN.md §5; paper §4.5, §5.7), built in one place
// for `sert eval` (apps/sert/cmd_eval.cc) and the experiments (experiments/algorithms.cc):
// the trained learner of the member that flies the evaluated fleet, the run's policy bank
// for the smaller fleets it may shrink to, and the fault-tolerant execution, kPlus for
// SERT-DQN+ and kStale for every other learned algorithm.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "sert/fault/fault_tolerant_policy.h"
#include "sert/train/run_config.h"
#include "sert/world/scenario.h"
#include "sert/world/world.h"

namespace sert::train {

// The algorithm an evaluation of a run flies: `requested`, or the run's own learner.algo when
// empty; anything but the run's algorithm or sert-dqn+ (SERT-DQN+'s execution of a run) is an
// InputError naming `option` ("--algo" on the command line, "algo" from Python).
struct EvalAlgo {
  std::string name;
  bool plus = false;  // sert-dqn+
};
EvalAlgo ResolveEvalAlgo(const std::string& requested, const std::string& run_algo,
                         std::string_view option);

// A move prior asked for at execution (`sert eval --move-prior`, Python's `move_prior`) needs
// the window observation: an InputError naming `option`, the value and `member` otherwise.
void CheckMovePriorOption(std::optional<double> move_prior, const RunConfig& member_cfg,
                          const std::string& member, std::string_view option);

// `member` is RunForFleet(run_dir, world.num_uavs()) and `member_cfg` its config; the bank's
// members are loaded for `scenario` (file paths relative to `base_dir`). `plus` selects
// SERT-DQN+, `loop_guard` the loop guard of greedy execution (fault/loop_guard.h); `name` is
// the policy's name in summaries and traces; `move_prior`, where given, the move prior β every
// network of the run flies with instead of its trained learner.move_prior
// (Learner::SetMovePrior). Throws InputError naming the file on a missing or mismatched model;
// a move prior for a learner without the window observation is SetMovePrior's InputError
// (callers name their option first with CheckMovePriorOption).
std::unique_ptr<fault::FaultTolerantPolicy> MakeEvalPolicy(
    const std::string& run_dir, const std::string& member, const RunConfig& member_cfg,
    const world::ScenarioConfig& scenario, const std::string& base_dir, const world::World& world,
    bool plus, bool loop_guard, std::string name, std::optional<double> move_prior = {});

}  // namespace sert::train
