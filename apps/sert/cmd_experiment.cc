// `sert experiment list|run|merge`: the paper's experiments (DESIGN.md §6; paper §5), one
// spec per figure or table (experiments/specs.h). `run NAME --out DIR` trains and evaluates
// every run of the spec on --jobs worker threads, resumes a killed experiment from the runs
// it finished, and writes results.csv, summary.json, the plots and report.md; `--seeds K` and
// `--train-episodes N` shrink a size to fit a machine (the report says so); `--shard I/N`
// runs every N-th run from the I-th on, and `merge DIRS... --out DIR` combines the shards;
// `--reuse-training DIR` copies the finished trainings of another experiment's folder into
// the runs that have the same training config instead of training them again.
#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "sert/agents/learner_presets.h"
#include "sert/core/run_lock.h"
#include "sert/core/error.h"
#include "sert/experiments/run_plan.h"
#include "sert/experiments/runner.h"
#include "sert/experiments/specs.h"

namespace sert::cli {

namespace {

struct RunArgs {
  std::string name;
  bool quick = false;
  int seeds = 0;
  int train_episodes = 0;
  std::string learner_preset;  // "": agents::kDefaultLearnerPreset
  int jobs = 2;
  std::string shard;
  bool no_plots = false;
  std::vector<std::string> reuse_training;
  std::string out_dir;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool no_plots = false;
};

std::string SizeText(const experiments::ExperimentSpec& spec, const experiments::Size& s) {
  const auto runs = experiments::PlanRuns(spec, s);
  return fmt::format("{} runs: {} seeds × {} train / {} eval episodes", runs.size(), s.seeds,
                     s.train_episodes, s.eval_episodes);
}

void List() {
  for (const auto& spec : experiments::PaperSpecs()) {
    std::string algos;
    for (const auto& a : spec.algorithms) algos += (algos.empty() ? "" : ", ") + a;
    std::string conds;
    for (const auto& c : spec.conditions) conds += (conds.empty() ? "" : ", ") + c.key;
    const std::string section = spec.paper_section.empty() ? "-" : "§" + spec.paper_section;
    fmt::print("{:<9} {:<7} {}\n", spec.name, section, spec.title);
    fmt::print("          conditions  {}\n", conds);
    fmt::print("          algorithms  {}\n", algos);
    fmt::print("          full        {}\n", SizeText(spec, spec.full));
    fmt::print("          quick       {}\n", SizeText(spec, spec.quick));
    for (const auto& m : experiments::UnavailableAlgorithms(spec)) {
      fmt::print("          missing     {}: {}\n", m.name, m.missing);
    }
  }
}

void PrintOutcome(const experiments::ExperimentOutcome& o, const std::string& out_dir) {
  fmt::print("  runs                {} of {} finished ({} new, {} diverged)\n",
             o.runs_skipped + o.runs_new, o.runs_total, o.runs_new, o.runs_diverged);
  if (o.trainings_reused > 0) {
    fmt::print("  trainings reused    {} (--reuse-training)\n", o.trainings_reused);
  }
  fmt::print("  wall time           {:.1f} s\n", o.wall_s);
  fmt::print("  wrote               {}/report.md, results.csv, summary.json{}\n", out_dir,
             o.plots_written ? ", plots" : "");
  if (!o.plot_error.empty()) {
    throw std::runtime_error("results written, but the plots failed: " + o.plot_error);
  }
}

void Run(const RunArgs& args) {
  const experiments::ExperimentSpec& spec = experiments::FindSpec(args.name);
  CheckOutputFolder(args.out_dir, "--out");
  experiments::RunOptions opt;
  opt.quick = args.quick;
  opt.seeds = args.seeds;
  opt.train_episodes = args.train_episodes;
  opt.learner_preset = args.learner_preset;
  // An unknown name is refused before --out exists.
  if (!args.learner_preset.empty()) agents::FindLearnerPreset(args.learner_preset);
  opt.jobs = args.jobs;
  if (!args.shard.empty()) opt.shard = experiments::ParseShard(args.shard);
  opt.plots = !args.no_plots;
  opt.reuse_training = args.reuse_training;
  // A folder that holds no experiment is refused before --out exists, too.
  for (const auto& d : args.reuse_training) (void)experiments::ExperimentNameIn(d);
  std::string reuse_text;
  for (const auto& d : args.reuse_training) reuse_text += " --reuse-training " + d;
  opt.command = fmt::format(
      "sert experiment run {}{}{}{}{}{}{}{} --out {}", args.name, args.quick ? " --quick" : "",
      args.seeds > 0 ? fmt::format(" --seeds {}", args.seeds) : "",
      args.train_episodes > 0 ? fmt::format(" --train-episodes {}", args.train_episodes) : "",
      args.learner_preset.empty() ? "" : " --learner-preset " + args.learner_preset,
      args.jobs != 2 ? fmt::format(" --jobs {}", args.jobs) : "",
      args.shard.empty() ? "" : " --shard " + args.shard, reuse_text, args.out_dir);
  opt.on_run = [](int finished, int total, const std::string& line) {
    fmt::print("  [{}/{}] {}\n", finished, total, line);
    std::fflush(stdout);
  };
  fmt::print("experiment {} ({}), {} size{}, learner preset {}, {} jobs\n", spec.name, spec.title,
             args.quick ? "quick" : "full",
             args.train_episodes > 0
                 ? fmt::format(" with {} training episodes per run", args.train_episodes)
                 : "",
             args.learner_preset.empty() ? std::string(agents::kDefaultLearnerPreset)
                                         : args.learner_preset,
             args.jobs);
  // One writer per experiment folder (core/run_lock.h): a second run into it would race the
  // first over the same trainings.
  const FolderLock lock(args.out_dir, "--out");
  PrintOutcome(experiments::RunExperiment(spec, opt, args.out_dir), args.out_dir);
}

void Merge(const MergeArgs& args) {
  if (args.dirs.empty()) ThrowInput("experiment merge needs the shard folders (DIRS...)");
  const std::string name = experiments::ExperimentNameIn(args.dirs.front());
  std::string command = "sert experiment merge";
  for (const auto& d : args.dirs) command += " " + d;
  command += " --out " + args.out_dir;
  const FolderLock lock(args.out_dir, "--out");
  fmt::print("merging {} shard folders of {}\n", args.dirs.size(), name);
  PrintOutcome(experiments::MergeExperiments(experiments::FindSpec(name), args.dirs, args.out_dir,
                                             !args.no_plots, command),
               args.out_dir);
}

}  // namespace

void AddExperimentCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("experiment", "run the paper's experiments (one per figure/table)");
  cmd->require_subcommand(1);

  cmd->add_subcommand("list", "list the experiments with their sizes")->callback(List);

  auto run_args = std::make_shared<RunArgs>();
  auto* run = cmd->add_subcommand("run", "train, evaluate, plot and report one experiment");
  run->add_option("name", run_args->name, "experiment name (see sert experiment list)")->required();
  run->add_flag("--quick", run_args->quick,
                "the CI size (a few training episodes: the pipeline, not a result)");
  run->add_option("--seeds", run_args->seeds, "seeds per condition and algorithm (default: spec)")
      ->check(CLI::Range(1, 1000));
  run->add_option("--train-episodes", run_args->train_episodes,
                  "training episodes per learned run (default: spec), to shorten a size")
      ->check(CLI::Range(1, 10000000));
  run->add_option("--learner-preset", run_args->learner_preset,
                  "learner preset under every run (default " +
                      std::string(agents::kDefaultLearnerPreset) + "; " +
                      agents::LearnerPresetNames() + ")")
      ->type_name("NAME");
  run->add_option("--jobs", run_args->jobs, "runs in parallel (one thread each)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  run->add_option("--shard", run_args->shard, "run the I-th of N slices (0 <= I < N)")
      ->type_name("I/N");
  run->add_flag("--no-plots", run_args->no_plots, "skip the plots");
  run->add_option("--reuse-training", run_args->reuse_training,
                  "another experiment's output folder (repeatable): a run whose training config "
                  "equals a finished training there copies it instead of training");
  run->add_option("--out", run_args->out_dir, "output folder (rerun to resume)")
      ->required()
      ->type_name("DIR");
  run->callback([run_args] { Run(*run_args); });

  auto merge_args = std::make_shared<MergeArgs>();
  auto* merge = cmd->add_subcommand("merge", "combine the folders of --shard runs");
  merge->add_option("dirs", merge_args->dirs, "shard output folders")->required();
  merge->add_option("--out", merge_args->out_dir, "merged output folder")
      ->required()
      ->type_name("DIR");
  merge->add_flag("--no-plots", merge_args->no_plots, "skip the plots");
  merge->callback([merge_args] { Merge(*merge_args); });
}

}  // namespace sert::cli
