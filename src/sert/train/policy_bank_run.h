// A policy bank as a run directory (paper §5.7.1: the networks are "trained for both two-
// and three-UAV configurations"; DESIGN.md §5): `sert train --fleet-sizes 1,2,3` trains one
// ordinary run per fleet size into
//   RUN_DIR/bank.json       {"fleet_sizes": [1, 2, 3]}
//   RUN_DIR/fleet-<k>/      a complete run (trainer.h) with fleet.uavs = k
// Each sub-run has the config's scenario with fleet.uavs = k, the first k fixed starts, and
// no fault schedule (the paper trains every configuration fault-free), and the same seed;
// train.midmission_rate applies to the members for fewer UAVs than the fleet (the survivors'
// networks) and is 0 for the others, which fly from the mission start.
// For evaluation the bank's member for the evaluated fleet size flies the mission and the
// others form the fault::PolicyBank the survivors switch to after failures.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sert/agents/learner.h"
#include "sert/fault/policy_bank.h"
#include "sert/train/run_config.h"
#include "sert/train/trainer.h"
#include "sert/world/world.h"

namespace sert::train {

// Parses "1,2,3" (distinct sizes in 1..8); InputError naming the value otherwise.
std::vector<int> ParseFleetSizes(const std::string& text);

// The config of the sub-run for fleet size `k` (see above).
RunConfig BankMemberConfig(const RunConfig& cfg, int k);

// Trains every member in turn; `run_dir` must not hold a run yet.
std::vector<TrainOutcome> TrainBank(const RunConfig& cfg, const std::vector<int>& fleet_sizes,
                                    const std::string& config_base_dir, const std::string& run_dir,
                                    const TrainOptions& options = {});

bool IsBankRun(const std::string& run_dir);
// The sizes of bank.json (InputError naming the file when bad).
std::vector<int> BankFleetSizes(const std::string& run_dir);
std::string BankMemberDir(const std::string& run_dir, int k);

// The config.toml of the run that RUN_DIR flies by default (RUN_DIR itself, or a bank's
// member for its largest fleet), read as the scenario it flies (sert eval and render, Python's
// run scenarios): the table without train.grid_sides, whose sides were its training's grids,
// since a run flies the one grid its scenario describes (a map file or starts included).
// InputError when RUN_DIR holds no run.
struct RunScenarioTable {
  std::string member;  // the run directory read
  std::string path;    // its config.toml
  toml::table table;
};
RunScenarioTable ReadRunScenarioTable(const std::string& run_dir);

// The run that flies a fleet of `k`: RUN_DIR itself for an ordinary run, the member for a
// bank (InputError when the bank has no member for k).
std::string RunForFleet(const std::string& run_dir, int k);

// Every member of the bank except `exclude`, each loaded for `scenario` with fleet.uavs = k
// (empty for an ordinary run); with `move_prior`, each flies that move prior
// (Learner::SetMovePrior).
fault::PolicyBank LoadPolicyBank(const std::string& run_dir, const world::ScenarioConfig& scenario,
                                 const std::string& base_dir, int exclude,
                                 std::optional<double> move_prior = {});

}  // namespace sert::train
