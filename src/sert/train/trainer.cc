// Starting and resuming runs, and the run directory (see trainer.h): the config resolved
// and checked before anything is written (paths made absolute, the memory estimate, the
// demonstrations' planners), one writer per run directory, run.json, and the config hash a
// resumed run must keep. The loop itself is training_loop.h.
#include "sert/train/trainer.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "sert/agents/learner.h"
#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/core/run_lock.h"
#include "sert/core/text.h"
#include "sert/train/demonstrations.h"
#include "sert/train/memory_estimate.h"
#include "sert/train/training_loop.h"

namespace sert::train {

namespace fs = std::filesystem;

namespace {

// A relative path becomes absolute (against `base_dir` where it exists there), so the run
// directory works from anywhere.
void MakeAbsolute(std::string& file, const std::string& base_dir) {
  if (file.empty() || !fs::path(file).is_relative()) return;
  fs::path p = base_dir.empty() ? fs::path(file) : fs::path(base_dir) / file;
  if (!fs::exists(p)) p = fs::path(file);
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(p), ec);
  file = ec ? p.string() : abs.string();
}

RunConfig Resolve(RunConfig cfg, const std::string& base_dir) {
  MakeAbsolute(cfg.scenario.map.file, base_dir);
  // init_from names a model file or a run directory (its model.safetensors).
  MakeAbsolute(cfg.train.init_from, base_dir);
  if (!cfg.train.init_from.empty() && fs::is_directory(cfg.train.init_from))
    cfg.train.init_from = (fs::path(cfg.train.init_from) / "model.safetensors").string();
  // The config records the sampler a MADQN run really uses: each UAV's own replay.
  if (agents::ParseChoices(cfg.learner).algo == agents::Algo::kMadqn) {
    cfg.replay.sampler = "independent";
  }
  return cfg;
}

}  // namespace

void WriteRunJson(const std::string& run_dir, const RunConfig& cfg, const world::World& w,
                  const std::string& status, const LoopState& loop, const std::string& error) {
  nlohmann::json j;
  j["algo"] = cfg.learner.algo;
  j["seed"] = cfg.train.seed;
  j["episodes"] = cfg.train.episodes;
  j["episodes_done"] = loop.episode;
  j["env_steps"] = loop.env_steps;
  j["uavs"] = w.num_uavs();
  j["rows"] = w.rows();
  j["cols"] = w.cols();
  j["status"] = status;
  j["wall_s"] = loop.wall_s;
  if (loop.setup_wall_s > 0) j["setup_wall_s"] = loop.setup_wall_s;
  if (!error.empty()) j["error"] = error;
  j["config_hash"] = ConfigHash(cfg);
  WriteFileAtomic(fs::path(run_dir) / "run.json", j.dump(2) + "\n");
}

RunConfig ReadRunConfig(const std::string& run_dir) {
  const fs::path path = fs::path(run_dir) / "config.toml";
  if (!fs::exists(path)) {
    ThrowInput("'{}' is not a run directory: {} is missing", run_dir, path.string());
  }
  return config::Read<RunConfig>(config::ParseTomlFile(path.string()), path.string());
}

namespace {

bool HasCheckpoint(const fs::path& dir) {
  return fs::exists(dir / "checkpoint" / "loop.json") ||
         fs::exists(dir / "checkpoint.old" / "loop.json");
}

// run.json's config_hash is the hash of the config the run started with: a config.toml edited
// since would make the resumed half of the run train on another config than the first half.
void CheckConfigHash(const std::string& run_dir, const RunConfig& cfg) {
  const fs::path path = fs::path(run_dir) / "run.json";
  if (!fs::exists(path)) return;  // killed between writing config.toml and run.json
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    ThrowInput("{}: malformed run.json: {}", path.string(), Printable(e.what()));
  }
  if (!j.is_object() || !j.contains("config_hash") || !j["config_hash"].is_string()) {
    ThrowInput("{}: run.json has no config_hash string", path.string());
  }
  const std::string want = j["config_hash"].get<std::string>();
  const std::string got = ConfigHash(cfg);
  if (want != got) {
    ThrowInput(
        "{}: the config's hash is {} but run.json says {}: config.toml was edited after the run "
        "started (a resumed run must keep its config; start a new run with --out instead)",
        (fs::path(run_dir) / "config.toml").string(), got, Printable(want));
  }
}

}  // namespace

TrainOutcome Train(const RunConfig& cfg, const std::string& config_base_dir,
                   const std::string& run_dir, const TrainOptions& options) {
  // The saved config must read back (Resume reads it): validate it through the same reader
  // before anything is written, so an out-of-range value fails now, not at resume time.
  const RunConfig resolved = Resolve(cfg, config_base_dir);
  const std::string source = (fs::path(run_dir) / "config.toml").string();
  config::Read<RunConfig>(config::ParseToml(config::ToToml(resolved), source), source);
  if (!resolved.train.init_from.empty()) {
    // A model whose primary networks do not fit this run fails now, before anything is written.
    auto world = world::World::Make(resolved.scenario);
    agents::MakeLearner(resolved.learner, resolved.replay, *world, 0, 1)
        ->InitFrom(resolved.train.init_from);
  }
  {
    const auto world = world::World::Make(resolved.scenario);
    CheckMemoryFits(resolved, *world, /*with_replay=*/true);
    // Demonstrations from an exact planner on a grid past its limits fail now, too, on every
    // grid the run flies.
    CheckDemonstrations(resolved.learner, world, static_cast<uint64_t>(resolved.train.seed));
    for (const auto& side : SideWorlds(resolved, *world)) {
      CheckDemonstrations(resolved.learner, side, static_cast<uint64_t>(resolved.train.seed));
    }
  }
  // One writer per run directory (core/run_lock.h); held until this returns.
  const FolderLock lock(run_dir, "run directory");
  if (fs::exists(fs::path(run_dir) / "config.toml")) {
    if (HasCheckpoint(run_dir) || fs::exists(fs::path(run_dir) / "model.safetensors")) {
      ThrowInput("'{}' already holds a run; use --resume {} to continue it or choose another --out",
                 run_dir, run_dir);
    }
    // A run killed before its first checkpoint left nothing to resume: start it over.
    const std::string note = fmt::format(
        "sert: note: '{}' holds a run stopped before its first checkpoint; starting over\n",
        Printable(run_dir));
    std::fwrite(note.data(), 1, note.size(), stderr);
  }
  TrainingLoop loop(resolved, run_dir, options);
  loop.StartFresh();
  return loop.Run();
}

TrainOutcome Resume(const std::string& run_dir, const TrainOptions& options) {
  const RunConfig cfg = ReadRunConfig(run_dir);
  const FolderLock lock(run_dir, "run directory");
  CheckConfigHash(run_dir, cfg);
  CheckMemoryFits(cfg, *world::World::Make(cfg.scenario), /*with_replay=*/true);
  TrainingLoop loop(cfg, run_dir, options);
  if (!HasCheckpoint(run_dir) && !fs::exists(fs::path(run_dir) / "model.safetensors")) {
    // Killed before its first checkpoint: episode 0 is a pure function of the config, so
    // starting over is the resume (the same result as an uninterrupted run).
    loop.StartFresh();
  } else {
    loop.LoadCheckpoint();
  }
  return loop.Run();
}

}  // namespace sert::train
