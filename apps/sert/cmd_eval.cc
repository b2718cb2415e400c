// `sert eval`: rolls out the greedy policy of a trained run on fresh seeded episodes and
// writes metrics.csv and summary.json with the same columns as `sert simulate`, so learned
// and classical planners compare directly. The scenario is the run's own unless --preset /
// --scenario give another (same grid and fleet size, e.g. with faults); --set overrides
// either.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "results_output.h"
#include "scenario_loading.h"
#include "sert/core/error.h"
#include "sert/train/evaluate.h"
#include "sert/train/trainer.h"

namespace sert::cli {

namespace {

struct EvalArgs {
  std::string run_dir;
  ScenarioArgs scenario;
  int episodes = 100;
  uint64_t seed = 1;
  std::string out_dir;
  std::string trace_file;
};

void RunEval(const EvalArgs& args) {
  namespace fs = std::filesystem;
  const train::RunConfig run_cfg = train::ReadRunConfig(args.run_dir);
  LoadedScenario sc;
  if (args.scenario.scenario_file.empty() && args.scenario.preset.empty()) {
    // The run's own scenario (its saved config), with any --map / --set on top.
    ConfigSource src;
    const std::string path = (fs::path(args.run_dir) / "config.toml").string();
    src.table = config::ParseTomlFile(path);
    src.source = path;
    src.name = fs::path(args.run_dir).filename().string();
    if (!args.scenario.map_file.empty()) {
      const std::string map = fs::absolute(args.scenario.map_file).lexically_normal().string();
      config::ApplyOverride(src.table, "map.file=\"" + map + "\"");
    }
    for (const std::string& o : args.scenario.overrides) config::ApplyOverride(src.table, o);
    sc = BuildScenario(src, ReadConfig<train::RunConfig>(src).scenario);
  } else {
    sc = LoadScenario(args.scenario);
  }
  auto learner = train::LoadTrainedLearner(args.run_dir, run_cfg, *sc.world);
  train::LearnedPolicy policy(learner, run_cfg.learner.algo);
  RolloutRequest req;
  req.label = run_cfg.learner.algo;
  req.episodes = args.episodes;
  req.seed = args.seed;
  req.out_dir = args.out_dir;
  req.trace_file = args.trace_file;
  req.extra["run"] = args.run_dir;
  req.extra["algo"] = run_cfg.learner.algo;
  RunAndWriteRollouts(sc, policy, req);
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "evaluate a trained run on fresh seeded episodes");
  cmd->add_option("--run", args->run_dir, "run directory written by sert train")
      ->required()
      ->type_name("RUN_DIR");
  AddScenarioOptions(*cmd, args->scenario);
  cmd->add_option("--episodes", args->episodes, "evaluation episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 100'000'000));
  cmd->add_option("--seed", args->seed, "evaluation seed")->capture_default_str();
  cmd->add_option("--out", args->out_dir, "output folder")->required()->type_name("DIR");
  cmd->add_option("--trace", args->trace_file, "write every step as CSV to FILE")
      ->type_name("FILE");
  cmd->callback([args] { RunEval(*args); });
}

}  // namespace sert::cli
