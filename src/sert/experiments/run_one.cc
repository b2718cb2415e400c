// One training + evaluation run (see run_one.h).
#include "sert/experiments/run_one.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "sert/core/atomic_file.h"
#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/experiments/algorithms.h"
#include "sert/experiments/path_record.h"
#include "sert/planners/rollout.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"
#include "sert/world/env.h"

namespace sert::experiments {

namespace fs = std::filesystem;

namespace {

constexpr double kCoverageProbeS = 100.0;  // paper Fig. 13: coverage rate after 100 s

// Trains one run directory, resuming a checkpoint left by a killed invocation.
void TrainOneOrResume(const train::RunConfig& cfg, const std::string& train_dir) {
  const fs::path dir(train_dir);
  const train::TrainOptions quiet{.progress = false};
  if (fs::exists(dir / "config.toml") &&
      config::ToToml(train::ReadRunConfig(train_dir)) != config::ToToml(cfg)) {
    ThrowInput(
        "{} holds a training run of another config (was the spec or the base config "
        "changed?); use a fresh --out",
        train_dir);
  }
  if (fs::exists(dir / "model.safetensors")) return;
  if (fs::exists(dir / "checkpoint" / "loop.json") ||
      fs::exists(dir / "checkpoint.old" / "loop.json")) {
    train::Resume(train_dir, quiet);
    return;
  }
  // Killed before its first checkpoint: nothing to keep.
  fs::remove_all(dir);
  train::Train(cfg, "", train_dir, quiet);
}

// Trains the run (or its policy bank) into `train_dir`. Returns "" on success, else the
// divergence message.
std::string TrainOrResume(const train::RunConfig& cfg, const std::vector<int>& bank,
                          const std::string& train_dir) {
  try {
    if (bank.empty()) {
      TrainOneOrResume(cfg, train_dir);
      return "";
    }
    // The layout of train::TrainBank, member by member so that each one resumes.
    const fs::path bank_file = fs::path(train_dir) / "bank.json";
    if (!fs::exists(bank_file)) {
      WriteFileAtomic(bank_file, nlohmann::json{{"fleet_sizes", bank}}.dump(2) + "\n");
    }
    for (int k : bank) {
      TrainOneOrResume(train::BankMemberConfig(cfg, k), train::BankMemberDir(train_dir, k));
    }
    return "";
  } catch (const NumericError& e) {
    return e.what();
  }
}

// Wall time and environment steps of the training, summed over members and resumed
// invocations (their run.json files).
std::pair<double, long long> ReadTrainingCost(const std::vector<int>& bank,
                                              const std::string& train_dir) {
  std::vector<std::string> dirs;
  if (bank.empty()) dirs.push_back(train_dir);
  for (int k : bank) dirs.push_back(train::BankMemberDir(train_dir, k));
  double wall = 0;
  long long steps = 0;
  for (const auto& d : dirs) {
    const nlohmann::json j =
        nlohmann::json::parse(ReadFile(fs::path(d) / "run.json"), nullptr, false);
    if (!j.is_object()) continue;
    wall += j.value("wall_s", 0.0);
    steps += j.value("env_steps", 0LL);
  }
  return {wall, steps};
}

// learning_curve.csv of the run as {"episode": [...], "return": [...], ...} (every column).
nlohmann::json ReadLearningCurve(const std::string& train_dir) {
  const fs::path path = fs::path(train_dir) / "learning_curve.csv";
  nlohmann::json out = nlohmann::json::object();
  if (!fs::exists(path)) return out;
  std::istringstream in(ReadFile(path));
  std::string line;
  std::vector<std::string> names;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string cur;
    for (char ch : l) {
      if (ch == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    f.push_back(cur);
    return f;
  };
  if (!std::getline(in, line)) return out;
  names = split(line);
  for (const auto& n : names) out[n] = nlohmann::json::array();
  // Only the columns the plots and reports read; losses are blank before training starts.
  while (std::getline(in, line)) {
    const auto f = split(line);
    for (size_t k = 0; k < names.size() && k < f.size(); ++k) {
      if (f[k].empty()) {
        out[names[k]].push_back(nullptr);
      } else {
        out[names[k]].push_back(std::stod(f[k]));
      }
    }
  }
  return out;
}

// The paired baseline of a fault condition: the same networks (or planner) on the same
// evaluation episodes with the fault schedule taken out (random faults are drawn after the
// layout, so the layouts are the same), the columns the paired statistics read (paired.h).
nlohmann::json FaultFreeEpisodes(const AlgoMode& mode, const std::string& train_dir,
                                 const train::RunConfig& eval_cfg, const Size& size,
                                 uint64_t eval_seed) {
  world::ScenarioConfig scenario = eval_cfg.scenario;
  scenario.faults = world::FaultConfig{};
  const auto world = world::World::Make(scenario);
  Evaluator evaluator(mode, train_dir, scenario, *world);
  world::Env env(world);
  nlohmann::json out = nlohmann::json::array();
  for (int k = 0; k < size.eval_episodes; ++k) {
    const uint64_t seed = planners::EpisodeSeed(eval_seed, k);
    const world::EpisodeMetrics m = evaluator.Run(env, seed, nullptr).metrics;
    out.push_back({{"episode", k},
                   {"episode_seed", seed},
                   {"success", m.success ? 1.0 : 0.0},
                   {"coverage_time_s", m.coverage_time_s},
                   {"mission_time_s", m.mission_time_s},
                   {"overlap_cells", m.overlap_cells},
                   {"covered_fraction", m.covered_fraction}});
  }
  return out;
}

}  // namespace

std::string RunConfigHash(const ExperimentSpec& spec, const Size& size, const RunKey& run) {
  const std::string text = config::ToToml(TrainConfigOf(spec, size, run)) +
                           config::ToToml(EvalConfigOf(spec, size, run)) +
                           fmt::format("eval_episodes={}\nalgo={}\nbank={}\n", size.eval_episodes,
                                       run.algo, nlohmann::json(spec.bank_fleet_sizes).dump());
  return fmt::format("{:016x}", config::Fnv1a(text));
}

bool RunFinished(const std::string& run_dir) {
  return fs::exists(fs::path(run_dir) / "result.json");
}

std::vector<std::pair<std::string, double>> EpisodeColumns(const world::EpisodeMetrics& m,
                                                           double dt_s) {
  auto cols = world::ScalarMetrics(m);
  // coverage_curve[k] is the covered fraction after k steps; an ended episode keeps its last.
  double at100 = 0;
  if (!m.coverage_curve.empty()) {
    const auto k = static_cast<size_t>(std::llround(kCoverageProbeS / dt_s));
    at100 = m.coverage_curve[std::min(k, m.coverage_curve.size() - 1)];
  }
  cols.emplace_back(kCoverageAt100s, at100);
  return cols;
}

nlohmann::json ExecuteRun(const ExperimentSpec& spec, const Size& size, const RunKey& run,
                          const std::string& run_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const AlgoMode mode = ModeOf(run.algo);
  const Condition& cond = spec.conditions.at(static_cast<size_t>(run.condition));
  const train::RunConfig train_cfg = TrainConfigOf(spec, size, run);
  const train::RunConfig eval_cfg = EvalConfigOf(spec, size, run);
  const std::string train_dir = (fs::path(run_dir) / "train").string();

  nlohmann::json r;
  r["experiment"] = spec.name;
  r["id"] = run.id;
  r["condition"] = cond.key;
  r["condition_label"] = cond.label;
  r["panel"] = cond.panel;
  r["x"] = cond.x;
  r["algo"] = run.algo;
  r["seed"] = run.seed;
  r["train_seed"] = train_cfg.train.seed;
  r["eval_seed"] = kEvalSeedOffset + run.seed;
  r["train_episodes"] = mode.kind == EvalKind::kPlanner ? 0 : train_cfg.train.episodes;
  r["uavs"] = eval_cfg.scenario.fleet.uavs;
  r["config_hash"] = RunConfigHash(spec, size, run);

  if (mode.kind != EvalKind::kPlanner) {
    const std::string diverged = TrainOrResume(train_cfg, spec.bank_fleet_sizes, train_dir);
    if (!diverged.empty()) {
      r["status"] = "diverged";
      r["error"] = diverged;
      r["episodes"] = nlohmann::json::array();
      r["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      WriteFileAtomic(fs::path(run_dir) / "result.json", r.dump(1) + "\n");
      return r;
    }
    r["learning_curve"] =
        ReadLearningCurve(Evaluator::TrainedRunFor(train_dir, eval_cfg.scenario.fleet.uavs));
    const auto [wall, steps] = ReadTrainingCost(spec.bank_fleet_sizes, train_dir);
    r["train_wall_s"] = wall;
    r["train_env_steps"] = steps;
  }
  const auto t_eval = std::chrono::steady_clock::now();

  // ---- evaluate on fresh seeded episodes ----
  const auto world = world::World::Make(eval_cfg.scenario);  // validates the scenario
  Evaluator evaluator(mode, train_dir, eval_cfg.scenario, *world);
  world::Env env(world);
  const double dt = world->dt_s();
  const auto eval_seed = static_cast<uint64_t>(kEvalSeedOffset + run.seed);
  nlohmann::json episodes = nlohmann::json::array();
  std::vector<double> curve_sum;  // covered fraction after k steps, summed over episodes
  std::vector<std::vector<float>> curves;
  PathRecorder path;
  for (int k = 0; k < size.eval_episodes; ++k) {
    const uint64_t seed = planners::EpisodeSeed(eval_seed, k);
    const Evaluator::Episode ep = evaluator.Run(env, seed, k == 0 ? &path : nullptr);
    const world::EpisodeMetrics& m = ep.metrics;
    if (k == 0) path.SetMetrics(m);
    nlohmann::json e;
    e["episode"] = k;
    e["episode_seed"] = seed;
    for (const auto& [name, v] : EpisodeColumns(m, dt)) e[name] = v;
    for (const auto& [name, v] : ep.fault_columns) e[name] = v;
    episodes.push_back(std::move(e));
    curves.push_back(m.coverage_curve);
  }
  if (eval_cfg.scenario.faults.Any())
    r["episodes_nofault"] = FaultFreeEpisodes(mode, train_dir, eval_cfg, size, eval_seed);
  size_t longest = 0;
  for (const auto& c : curves) longest = std::max(longest, c.size());
  curve_sum.assign(longest, 0.0);
  for (const auto& c : curves) {
    for (size_t s = 0; s < longest; ++s) {
      curve_sum[s] += c.empty() ? 0.0 : c[std::min(s, c.size() - 1)];
    }
  }
  for (double& v : curve_sum) v /= static_cast<double>(std::max<size_t>(curves.size(), 1));

  const auto t1 = std::chrono::steady_clock::now();
  r["status"] = "done";
  r["dt_s"] = dt;
  r["episodes"] = std::move(episodes);
  r["coverage_curve"] = curve_sum;
  r["path"] = path.ToJson();
  if (!r.contains("train_wall_s")) r["train_wall_s"] = 0.0;
  r["eval_wall_s"] = std::chrono::duration<double>(t1 - t_eval).count();
  r["wall_s"] = std::chrono::duration<double>(t1 - t0).count();
  WriteFileAtomic(fs::path(run_dir) / "result.json", r.dump(1) + "\n");
  return r;
}

}  // namespace sert::experiments
