// `sert render (--run RUN_DIR | --planner NAME ...) --seed S [--out FILE.png|.svg] [--html
// FILE.html]`: one episode drawn. --out is the path picture of paper Fig. 5, 6 and 15-17: the grid,
// the obstacles, each UAV's path in its own colour with its start (circle) and end (square),
// comm-loss stretches dashed and a failure marked with a cross; the recorded path is kept beside it
// as FILE.json. --html is the episode viewer (viz/viewer_page.h): a self-contained page that steps
// through the same episode.
// With --run the episode is episode --episode (default 0) of `sert eval --run RUN_DIR
// --seed S`, on the run's own scenario with any --set overrides (e.g. a fault schedule);
// `--algo sert-dqn+` flies a SERT-DQN run fault-tolerantly. With --planner it is episode
// --episode of `sert simulate --planner NAME --seed S` on the scenario of --preset,
// --scenario, --map and --set, as that command's --trace records it.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "scenario_loading.h"
#include "sert/core/atomic_file.h"
#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/core/run_lock.h"
#include "sert/core/text.h"
#include "sert/experiments/algorithms.h"
#include "sert/experiments/path_record.h"
#include "sert/experiments/plotting.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"
#include "sert/viz/trace_episode.h"
#include "sert/viz/viewer_page.h"

namespace sert::cli {

namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string run_dir;
  std::string planner;
  std::string plan_file;
  ScenarioArgs scenario;  // --set applies to the run's scenario too
  std::string seed = "1";
  int episode = 0;
  std::string algo;
  std::string out_file;
  std::string html_file;
  std::string title;
};

// Both recorders of the episode: the path picture's and the viewer's trace.
class BothTraces : public planners::TraceSink {
 public:
  BothTraces(planners::TraceSink& a, planners::TraceSink& b) : a_(a), b_(b) {}
  void OnStep(const world::Env& env) override {
    a_.OnStep(env);
    b_.OnStep(env);
  }
  void OnReturn(const world::Env& env, int uav) override {
    a_.OnReturn(env, uav);
    b_.OnReturn(env, uav);
  }

 private:
  planners::TraceSink& a_;
  planners::TraceSink& b_;
};

struct Rendered {
  world::EpisodeMetrics metrics;
  std::string algo;
  std::string name;  // the run's or scenario's name
};

Rendered RunTrainedEpisode(const RenderArgs& args, uint64_t seed, planners::TraceSink& trace) {
  if (!args.scenario.scenario_file.empty() || !args.scenario.preset.empty() ||
      !args.scenario.map_file.empty()) {
    ThrowInput("--scenario, --preset and --map go with --planner; a --run flies its own scenario");
  }
  if (!args.plan_file.empty()) ThrowInput("--plan goes with --planner plan, not with --run");
  // A bank run's scenario is its largest member's (as sert eval).
  train::RunScenarioTable run = train::ReadRunScenarioTable(args.run_dir);
  const train::RunConfig run_cfg = train::ReadRunConfig(run.member);
  ConfigSource src;
  src.source = run.path;
  src.table = std::move(run.table);
  src.name = fs::path(args.run_dir).filename().string();
  for (const std::string& o : args.scenario.overrides) config::ApplyOverride(src.table, o);
  const LoadedScenario sc = BuildScenario(src, ReadConfig<train::RunConfig>(src).scenario);
  Rendered out;
  out.algo = args.algo.empty() ? run_cfg.learner.algo : args.algo;
  out.name = src.name;
  experiments::Evaluator evaluator(experiments::ModeOf(out.algo), args.run_dir, sc.config,
                                   *sc.world);
  world::Env env(sc.world);
  out.metrics = evaluator.Run(env, seed, &trace).metrics;
  return out;
}

Rendered RunPlannerEpisode(const RenderArgs& args, uint64_t seed, planners::TraceSink& trace) {
  if (!args.algo.empty()) ThrowInput("--algo goes with --run, not with --planner");
  const LoadedScenario sc = LoadScenario(args.scenario);
  auto policy = planners::MakePlanner(args.planner, *sc.world, {args.plan_file});
  world::Env env(sc.world);
  Rendered out;
  out.algo = args.planner;
  out.name = sc.name;
  out.metrics = planners::RunEpisode(env, *policy, seed, &trace);
  return out;
}

// The picture's FILE.json beside FILE.png may replace only a path record of an earlier
// render (a simulate folder's summary.json, say, is refused before any work).
void CheckPathRecordSlot(const fs::path& json_file, const std::string& out_file) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(json_file, ec);
  if (ec || st.type() == fs::file_type::not_found) return;
  bool ours = false;
  if (st.type() == fs::file_type::regular) {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(json_file), nullptr, false);
    ours = j.is_object() && j.contains("uavs") && j["uavs"].is_array() && j.contains("algo") &&
           j["algo"].is_string() && j.contains("label") && j["label"].is_string() &&
           j.contains("metrics") && j["metrics"].is_object();
  }
  if (!ours) {
    ThrowInput(
        "--out {}: {} exists and is not the path record of an earlier sert render (the picture "
        "writes its path there); choose another --out",
        Printable(out_file), Printable(json_file.string()));
  }
}

// The files a render wrote, removed again unless it succeeds: a failed picture leaves no
// page, no path record and no log behind.
struct RemovedUnlessKept {
  std::vector<fs::path> files;
  bool keep = false;
  RemovedUnlessKept() = default;
  RemovedUnlessKept(const RemovedUnlessKept&) = delete;
  RemovedUnlessKept& operator=(const RemovedUnlessKept&) = delete;
  ~RemovedUnlessKept() {
    if (keep) return;
    std::error_code ec;
    for (const fs::path& f : files) fs::remove(f, ec);
  }
};

// Draws the path picture `out` from `json_file` with the plot script; the script's output
// goes to a private temporary log beside it, removed afterwards. Paths are handed over
// absolute, so none can start with '-' and be taken for an option.
void DrawPathPicture(const fs::path& json_file, const fs::path& out, RemovedUnlessKept& written) {
  const fs::path dir = fs::absolute(out).parent_path();
  std::string log = (dir / ("." + out.filename().string() + ".plot-log.XXXXXX")).string();
  const int fd = ::mkstemp(log.data());
  if (fd < 0) ThrowInput("--out {}: cannot write in its folder", Printable(out.string()));
  ::close(fd);
  written.files.emplace_back(log);
  written.files.push_back(out);
  std::string err = experiments::RunPlotScript(
      {"--paths", experiments::ShellQuote(fs::absolute(json_file).string()), "--out",
       experiments::ShellQuote(fs::absolute(out).string())},
      log);
  std::error_code ec;
  fs::remove(log, ec);
  if (!err.empty()) {
    err = err.substr(0, err.rfind(" (see "));  // the log is gone: its last line is in err
    throw std::runtime_error("the path picture failed: " + err);
  }
}

void Render(const RenderArgs& args) {
  if (args.run_dir.empty() == args.planner.empty()) {
    ThrowInput("give one of --run RUN_DIR (a trained run) and --planner NAME");
  }
  if (args.out_file.empty() && args.html_file.empty()) {
    ThrowInput(
        "give --out FILE.png|.svg (the path picture), --html FILE.html (the viewer) or both");
  }
  const fs::path out(args.out_file);
  fs::path json_file = out;
  json_file.replace_extension(".json");
  if (!args.out_file.empty()) {
    const std::string ext = out.extension().string();
    if (ext != ".png" && ext != ".svg") {
      ThrowInput("--out {}: expected a .png or .svg file", Printable(args.out_file));
    }
    CheckOutputFile(out, "--out", {});
    CheckPathRecordSlot(json_file, args.out_file);
  }
  if (!args.html_file.empty()) {
    std::vector<fs::path> reserved;
    if (!args.out_file.empty()) reserved = {out, json_file};
    CheckViewerOutput(args.html_file, "--html", reserved);
  }
  const uint64_t run_seed = ParseSeed(args.seed, "--seed");
  const uint64_t seed = planners::EpisodeSeed(run_seed, args.episode);

  experiments::PathRecorder path;
  planners::CsvTrace csv;
  csv.set_episode(args.episode);
  BothTraces both(path, csv);
  const Rendered r = args.planner.empty() ? RunTrainedEpisode(args, seed, both)
                                          : RunPlannerEpisode(args, seed, both);
  const world::EpisodeMetrics& m = r.metrics;
  const std::string label =
      fmt::format("{} on {}, seed {}, episode {}", r.algo, r.name, run_seed, args.episode);
  // Everything is built before the first file is written.
  std::string page;
  if (!args.html_file.empty()) {
    nlohmann::json data = viz::ReadTraceEpisode(csv.text(), "sert render", args.episode);
    data["label"] = args.title.empty() ? label : args.title;
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [name, v] : world::ScalarMetrics(m)) metrics[name] = v;
    data["metrics"] = std::move(metrics);
    page = viz::ViewerPage(data);
  }
  RemovedUnlessKept written;
  std::vector<std::string> wrote;
  if (!args.out_file.empty()) {
    path.SetMetrics(m);
    nlohmann::json j = path.ToJson();
    j["algo"] = r.algo;
    j["label"] = fmt::format("{}, seed {}, episode {}", r.name, run_seed, args.episode);
    WriteFileAtomic(json_file, j.dump() + "\n");
    written.files.push_back(json_file);
    DrawPathPicture(json_file, out, written);
    wrote.push_back(out.string());
    wrote.push_back(json_file.string());
  }
  if (!args.html_file.empty()) {
    WriteFileAtomic(args.html_file, page);
    wrote.insert(wrote.begin(), args.html_file);
  }
  written.keep = true;
  fmt::print("{}: {} seed {} episode {}: coverage time {:.0f} s, {} overlapped cells{}\n",
             Printable(wrote.front()), r.algo, run_seed, args.episode, m.coverage_time_s,
             m.overlap_cells, m.success ? "" : " (not covered)");
  std::string list;
  for (size_t k = 0; k < wrote.size(); ++k) {
    list += (k == 0 ? "" : k + 1 == wrote.size() ? " and " : ", ") + Printable(wrote[k]);
  }
  fmt::print("  wrote {}\n", list);
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand(
      "render", "draw one episode of a trained run or a planner (picture and/or HTML viewer)");
  cmd->add_option("--run", args->run_dir,
                  "run directory (sert train, or an experiment's RUN/train)")
      ->type_name("RUN_DIR");
  std::string names;
  for (const auto& n : planners::PlannerNames()) names += (names.empty() ? "" : "|") + n;
  cmd->add_option("--planner", args->planner, "a planner instead of a run: " + names)
      ->type_name("NAME")
      ->check(CLI::IsMember(planners::PlannerNames()));
  cmd->add_option("--plan", args->plan_file, "plan CSV (step,uav,action) for --planner plan")
      ->type_name("FILE");
  AddScenarioOptions(*cmd, args->scenario);
  cmd->add_option("--seed", args->seed, "seed (as sert eval / sert simulate --seed)")
      ->capture_default_str();
  cmd->add_option("--episode", args->episode, "episode of that seed")
      ->capture_default_str()
      ->check(CLI::Range(0, viz::kMaxEpisode));
  cmd->add_option("--algo", args->algo, "execution of a --run (default: the run's algorithm)");
  cmd->add_option("--out", args->out_file, "path picture (.png or .svg)")->type_name("FILE");
  cmd->add_option("--html", args->html_file, "episode viewer page (.html)")->type_name("FILE");
  cmd->add_option("--title", args->title,
                  "the viewer page's title (default: algorithm, name, seed)");
  cmd->callback([args] { Render(*args); });
}

}  // namespace sert::cli
