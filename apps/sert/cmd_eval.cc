// `sert eval`: rolls out the greedy policy of a trained run on fresh seeded episodes and
// writes metrics.csv and summary.json with the columns of `sert simulate` followed by the
// fault columns of fault/fault_runner.h, so learned and classical planners compare directly.
// The scenario is the run's own unless --preset / --scenario give another (same grid, e.g.
// with faults); --faults FILE replaces the [faults] table, and --set overrides either.
// --algo sert-dqn+ flies a SERT-DQN run with the fault-tolerant execution of DESIGN.md §5
// (paper §4.5); the run's own algorithm flies it greedily on each UAV's (stale) view. A bank
// run (sert train --fleet-sizes) flies its member for the scenario's fleet size, and the
// survivors of failures switch to the member for the new size.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "commands.h"
#include "results_output.h"
#include "scenario_loading.h"
#include "sert/agents/learner_config.h"
#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/core/progress.h"
#include "sert/core/run_lock.h"
#include "sert/core/text.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/learned_lookahead.h"
#include "sert/train/eval_policy.h"
#include "sert/train/evaluate.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"

namespace sert::cli {

namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::string run_dir;
  ScenarioArgs scenario;
  std::string faults_file;
  std::string algo;
  int episodes = 100;
  std::string seed = "1";
  std::string out_dir;
  std::string trace_file;
  bool loop_guard = false;
  int lookahead = 0;
  std::optional<double> move_prior;
};

// Replaces src's [faults] with the file's, then re-applies the --set faults.* overrides.
void ApplyFaultsFile(ConfigSource& src, const std::string& file,
                     const std::vector<std::string>& overrides) {
  const toml::table t = config::ParseTomlFile(file);
  for (const auto& [key, value] : t) {
    if (key.str() != "faults") {
      ThrowInput("{}: unexpected key '{}' (a faults file holds one [faults] table)", file,
                 key.str());
    }
  }
  const toml::table* faults = t["faults"].as_table();
  if (faults == nullptr) ThrowInput("{}: no [faults] table", file);
  src.table.insert_or_assign("faults", *faults);
  src.source += " + " + file;
  for (const std::string& o : overrides) {
    if (o.rfind("faults.", 0) == 0) config::ApplyOverride(src.table, o);
  }
}

std::string MetricsWithFaultsCsv(const std::vector<fault::FaultEpisode>& episodes,
                                 uint64_t run_seed) {
  std::vector<world::EpisodeMetrics> base;
  base.reserve(episodes.size());
  for (const auto& e : episodes) base.push_back(e.metrics);
  std::istringstream lines(MetricsCsv(base, run_seed));
  std::string csv;
  std::string line;
  for (int row = -1; std::getline(lines, line); ++row) {
    csv += line;
    if (row < 0) {
      // The per-UAV columns come with the fleet: the header follows the first episode.
      const fault::FaultMetrics none{};
      for (const auto& [name, v] :
           fault::FaultScalars(episodes.empty() ? none : episodes[0].faults))
        csv += "," + name;
    } else {
      for (const auto& [name, v] : fault::FaultScalars(episodes[static_cast<size_t>(row)].faults)) {
        fmt::format_to(std::back_inserter(csv), ",{}", v);
      }
    }
    csv += "\n";
  }
  return csv;
}

void RunEval(const EvalArgs& args) {
  const uint64_t seed = ParseSeed(args.seed, "--seed");
  // Output paths are checked first; the folder is created and owned (core/run_lock.h) once
  // the inputs are valid, before any episode runs.
  CheckOutputFolder(args.out_dir, "--out");
  if (!args.trace_file.empty()) CheckTraceFile(args.trace_file, args.out_dir);
  // The learner, replay and training are the run's: --set changes the scenario only.
  for (const std::string& o : args.scenario.overrides) {
    const std::string table = o.substr(0, o.find_first_of(".="));
    if (table == "learner" || table == "replay" || table == "train") {
      ThrowInput(
          "--set {}: eval flies the run's trained {}; --set changes the scenario only ([area], "
          "[map], [fleet], [rules], [comms], [rewards], [faults])",
          o,
          table == "learner"  ? "learner"
          : table == "replay" ? "learner's replay"
                              : "run");
    }
  }
  ConfigSource src;
  const bool own_scenario = args.scenario.scenario_file.empty() && args.scenario.preset.empty();
  if (own_scenario) {
    // The run's own scenario (its saved config; a bank's largest fleet), with --map / --set.
    train::RunScenarioTable run = train::ReadRunScenarioTable(args.run_dir);
    src.table = std::move(run.table);
    src.source = run.path;
    src.name = fs::path(args.run_dir).filename().string();
    if (!args.scenario.map_file.empty()) {
      const std::string map = ResolveMapArgument(args.scenario.map_file);
      config::ApplyOverride(src.table, "map.file=\"" + map + "\"");
    }
    for (const std::string& o : args.scenario.overrides) config::ApplyOverride(src.table, o);
  } else {
    src = LoadConfigSource(args.scenario);
  }
  if (!args.faults_file.empty()) ApplyFaultsFile(src, args.faults_file, args.scenario.overrides);
  const world::ScenarioConfig scenario = own_scenario ? ReadConfig<train::RunConfig>(src).scenario
                                                      : ReadConfig<world::ScenarioConfig>(src);
  const LoadedScenario sc = BuildScenario(src, scenario);
  const int fleet = sc.world->num_uavs();

  const std::string member = train::RunForFleet(args.run_dir, fleet);
  const train::RunConfig run_cfg = train::ReadRunConfig(member);
  const train::EvalAlgo resolved =
      train::ResolveEvalAlgo(args.algo, run_cfg.learner.algo, "--algo");
  const std::string& algo = resolved.name;
  const bool plus = resolved.plus;
  train::CheckMovePriorOption(args.move_prior, run_cfg, member, "--move-prior");
  const auto policy =
      train::MakeEvalPolicy(args.run_dir, member, run_cfg, sc.config, src.base_dir, *sc.world, plus,
                            args.loop_guard, algo, args.move_prior);

  std::unique_ptr<fault::LookaheadPolicy> lookahead;
  if (args.lookahead > 0)
    lookahead = std::make_unique<fault::LookaheadPolicy>(*policy, args.lookahead);
  world::Policy& flown = lookahead ? static_cast<world::Policy&>(*lookahead) : *policy;

  const FolderLock lock(args.out_dir, "--out");
  world::Env env(sc.world);
  std::unique_ptr<planners::CsvTrace> trace;
  if (!args.trace_file.empty()) trace = std::make_unique<planners::CsvTrace>();
  Progress progress(algo, args.episodes);
  int successes = 0;
  long long overrides = 0;
  const auto episodes = fault::RunFaultEpisodes(
      env, flown, plus ? policy.get() : nullptr, seed, args.episodes, trace.get(),
      [&](int k, const fault::FaultEpisode& e) {
        successes += e.metrics.success ? 1 : 0;
        if (lookahead) overrides += lookahead->overrides();
        progress.Update(k + 1, fmt::format("success {:.0f}%", 100.0 * successes / (k + 1)));
      });
  progress.Finish();

  std::vector<world::EpisodeMetrics> base;
  for (const auto& e : episodes) base.push_back(e.metrics);
  nlohmann::json summary = planners::Summarize(base);
  summary["faults"] = fault::SummarizeFaults(episodes);
  summary["policy"] = algo;
  summary["seed"] = seed;
  summary["scenario"] = sc.name;
  summary["config"] = ConfigJson(sc.config);
  summary["run"] = args.run_dir;
  summary["algo"] = algo;
  summary["loop_guard"] = args.loop_guard;
  summary["lookahead"] = args.lookahead;
  summary["move_prior"] = args.move_prior ? *args.move_prior : run_cfg.learner.move_prior;
  if (lookahead) {
    summary["lookahead_overrides_per_episode"] =
        static_cast<double>(overrides) / static_cast<double>(args.episodes);
  }

  const fs::path out(args.out_dir);
  WriteFileAtomic(out / "metrics.csv", MetricsWithFaultsCsv(episodes, seed));
  WriteFileAtomic(out / "summary.json", summary.dump(2) + "\n");
  WriteFileAtomic(out / "config.toml", config::ToToml(sc.config) + "\n");
  if (trace) WriteFileAtomic(args.trace_file, trace->text());

  const auto& m = summary["metrics"];
  const auto& f = summary["faults"];
  auto mean = [&](const char* name) { return m[name]["mean"].get<double>(); };
  fmt::print("{}: {}, {} episodes, seed {}\n", sc.name, algo, args.episodes, seed);
  fmt::print("  success rate        {:.1f} %\n", 100.0 * summary["success_rate"].get<double>());
  fmt::print("  coverage time       {:.1f} s (sd {:.1f})\n", mean("coverage_time_s"),
             m["coverage_time_s"]["std"].get<double>());
  fmt::print("  mission time        {:.1f} s\n", mean("mission_time_s"));
  fmt::print("  overlap cells       {:.2f}\n", mean("overlap_cells"));
  fmt::print("  lower bound         {:.1f} s\n", mean("lb_s"));
  fmt::print("  gap to lower bound  {:.3f}\n", summary["mean_lb_gap"].get<double>());
  if (args.loop_guard) {
    fmt::print("  loop-guard moves    {:.2f} per episode\n",
               f["loop_guard_overrides"]["mean"].get<double>());
  }
  if (args.move_prior) fmt::print("  move prior          {:g}\n", *args.move_prior);
  if (lookahead) {
    fmt::print("  lookahead moves     {:.2f} per episode (K = {})\n",
               summary["lookahead_overrides_per_episode"].get<double>(), args.lookahead);
  }
  if (sc.config.faults.Any()) {
    fmt::print("  steps disconnected  {:.2f}\n", f["steps_disconnected"]["mean"].get<double>());
    fmt::print("  predicted cells     {:.2f} ({:.2f} wrong)\n",
               f["predicted_cells"]["mean"].get<double>(),
               f["wrong_predictions"]["mean"].get<double>());
    fmt::print("  UAVs failed         {:.2f}, returned {:.2f}\n", mean("uavs_failed"),
               f["uavs_returned"]["mean"].get<double>());
  }
  fmt::print("  wrote {}, {}, {}{}\n", (out / "metrics.csv").string(),
             (out / "summary.json").string(), (out / "config.toml").string(),
             trace ? ", " + args.trace_file : std::string());
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "evaluate a trained run on fresh seeded episodes");
  cmd->add_option("--run", args->run_dir, "run directory written by sert train")
      ->required()
      ->type_name("RUN_DIR");
  AddScenarioOptions(*cmd, args->scenario);
  cmd->add_option("--faults", args->faults_file,
                  "fault schedule: a TOML file with a [faults] table")
      ->type_name("FILE");
  cmd->add_option("--algo", args->algo,
                  "sert-dqn+ for fault-tolerant execution of a sert-dqn run; default: the run's")
      ->check(CLI::IsMember({"sert-dqn+", "sert-dqn", "madqn", "qmix", "vdn"}));
  cmd->add_flag(
      "--loop-guard", args->loop_guard,
      "a UAV about to re-enter a cell it visited since its map last changed takes its "
      "least-visited move instead (breaks the loops of greedy policies; not in the paper)");
  cmd->add_option("--lookahead", args->lookahead,
                  "the UGV's rollout over the learned policy each step: K simulated steps of "
                  "the network, then the greedy completion (needs the link; 0: off; not in the "
                  "paper)")
      ->capture_default_str()
      ->check(CLI::Range(0, fault::LookaheadPolicy::kMaxHorizon))
      ->type_name("K");
  cmd->add_option("--move-prior", args->move_prior,
                  "fly the networks with move prior BETA: each move's Q-value plus BETA times "
                  "the window observation's scalar for that move toward the nearest cell left "
                  "(default: the run's learner.move_prior; not in the paper)")
      ->check(CLI::Range(0.0, agents::kMaxMovePrior))
      ->type_name("BETA");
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
