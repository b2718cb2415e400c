// `sert simulate`: runs a non-learning planner for K seeded episodes of a scenario and writes
// DIR/metrics.csv (one row per episode: index, seed and every scalar metric, the lower bound
// included), DIR/summary.json (means, standard deviations, success rate, mean gap to the
// lower bound, with the planner, seed, scenario name and the resolved config) and
// DIR/config.toml (the resolved config), all atomically. `--trace FILE` also writes every
// step of every episode. Prints a short summary; a progress line with ETA on a terminal.
// The files are those of `sert eval` (results_output.h), so planners and learned policies
// compare directly.
#include <memory>
#include <string>

#include "commands.h"
#include "results_output.h"
#include "scenario_loading.h"
#include "sert/core/run_lock.h"
#include "sert/core/text.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"

namespace sert::cli {

namespace {

struct SimulateArgs {
  ScenarioArgs scenario;
  std::string planner;
  std::string plan_file;
  int episodes = 100;
  std::string seed = "1";
  std::string out_dir;
  std::string trace_file;
};

void RunSimulate(const SimulateArgs& args) {
  const uint64_t seed = ParseSeed(args.seed, "--seed");
  // Output paths are checked first; the folder is created and owned (core/run_lock.h) once
  // the inputs are valid, before any episode runs.
  CheckOutputFolder(args.out_dir, "--out");
  if (!args.trace_file.empty()) CheckTraceFile(args.trace_file, args.out_dir);
  const LoadedScenario sc = LoadScenario(args.scenario);
  auto policy = planners::MakePlanner(args.planner, *sc.world, {args.plan_file});
  if (planners::UsesExactSearch(args.planner)) {
    // The exact planner's limits depend on the episode (its reachable free cells): the
    // first episode is solved here, so an instance past them is refused before --out exists.
    world::Env probe(sc.world);
    const uint64_t first = planners::EpisodeSeed(seed, 0);
    probe.Reset(first);
    policy->BeginEpisode(probe, planners::PolicySeed(first));
  }
  const FolderLock lock(args.out_dir, "--out");
  RolloutRequest req;
  req.label = args.planner;
  req.episodes = args.episodes;
  req.seed = seed;
  req.out_dir = args.out_dir;
  req.trace_file = args.trace_file;
  req.extra["planner"] = args.planner;
  RunAndWriteRollouts(sc, *policy, req);
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* cmd = app.add_subcommand("simulate", "run a non-learning planner on a scenario");
  AddScenarioOptions(*cmd, args->scenario);
  std::string names;
  for (const auto& n : planners::PlannerNames()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option("--planner", args->planner, "planner: " + names)
      ->required()
      ->type_name("NAME")
      ->check(CLI::IsMember(planners::PlannerNames()));
  cmd->add_option("--plan", args->plan_file, "plan CSV (step,uav,action) for --planner plan")
      ->type_name("FILE");
  cmd->add_option("--episodes", args->episodes, "number of episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 100'000'000));
  cmd->add_option("--seed", args->seed, "run seed (episode k uses a seed derived from it)")
      ->capture_default_str();
  cmd->add_option("--out", args->out_dir, "output folder")->required()->type_name("DIR");
  cmd->add_option("--trace", args->trace_file, "write every step as CSV to FILE")
      ->type_name("FILE");
  cmd->callback([args] { RunSimulate(*args); });
}

}  // namespace sert::cli
