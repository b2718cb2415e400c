// The experiment runner on a tiny spec: every file written with finite numbers, results
// independent of the worker count, resume after a kill (finished runs are kept, a run killed
// mid-training continues from its checkpoint) with results identical to an uninterrupted
// experiment, shards merged into exactly the unsharded result, and the folder checks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "experiments_test_util.h"
#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/experiments/aggregate.h"
#include "sert/experiments/algorithms.h"
#include "sert/experiments/path_record.h"
#include "sert/experiments/run_plan.h"
#include "sert/experiments/runner.h"
#include "sert/planners/planner.h"
#include "sert/train/evaluate.h"
#include "sert/train/trainer.h"
#include "sert/world/world.h"

namespace sert::experiments {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using testing::TempDir;

RunOptions Quiet(int jobs = 2) {
  RunOptions o;
  o.jobs = jobs;
  o.plots = false;
  o.command = "test";
  return o;
}

std::string Read(const std::string& dir, const char* file) {
  return ReadFile(fs::path(dir) / file);
}

TEST(Runner, WritesEveryFileWithFiniteNumbers) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();
  const std::string out = tmp.Sub("out");
  const ExperimentOutcome o = RunExperiment(spec, Quiet(), out);
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(o.runs_total, 12);
  EXPECT_EQ(o.runs_new, 12);
  for (const char* f : {"experiment.json", "results.csv", "summary.json", "report.md",
                        "learning_curves.csv", "coverage_curves.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  // One row per run × evaluation episode.
  EXPECT_EQ(testing::ExpectFiniteCsv(Read(out, "results.csv"), 8), 12 * 2);
  testing::ExpectFiniteCsv(Read(out, "learning_curves.csv"), 2);
  testing::ExpectFiniteCsv(Read(out, "coverage_curves.csv"), 2);
  const auto summary = nlohmann::json::parse(Read(out, "summary.json"));
  // 2 conditions × (3 algorithms + the lower bound).
  ASSERT_EQ(summary["cells"].size(), 8u);
  for (const auto& cell : summary["cells"]) {
    for (const auto& [name, m] : cell["metrics"].items()) {
      for (const char* k : {"mean", "std", "ci95"}) {
        EXPECT_TRUE(m[k].is_number() && std::isfinite(m[k].get<double>()))
            << cell["algo"] << " " << name << " " << k;
      }
      EXPECT_EQ(m["n"], 2);
    }
  }
  // The greedy planner covers the open 4 × 4 grid; the lower bound is below it.
  for (const auto& cell : summary["cells"]) {
    if (cell["algo"] == "greedy" && cell["condition"] == "obstacles0") {
      EXPECT_EQ(cell["metrics"]["success"]["mean"], 1.0);
    }
  }
  const std::string report = Read(out, "report.md");
  EXPECT_THAT(report, HasSubstr("| 0 obstacles | greedy |"));
  EXPECT_THAT(report, HasSubstr("lower-bound"));
  EXPECT_THAT(report, HasSubstr("```sh\ntest\n```"));
  // The seed-0 runs leave a path picture's data.
  EXPECT_TRUE(fs::exists(fs::path(out) / "paths" / "obstacles2__madqn__s0.json"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "paths" / "obstacles2__madqn__s1.json"));
  // Each learned run's training folder is an ordinary run directory.
  EXPECT_TRUE(fs::exists(fs::path(out) / "runs" / "obstacles0__sert-dqn__s1" / "train" /
                         "model.safetensors"));
}

TEST(Runner, ResultsDoNotDependOnTheWorkerCount) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();
  RunExperiment(spec, Quiet(1), tmp.Sub("one"));
  RunExperiment(spec, Quiet(2), tmp.Sub("two"));
  EXPECT_EQ(Read(tmp.Sub("one"), "results.csv"), Read(tmp.Sub("two"), "results.csv"));
  EXPECT_EQ(Read(tmp.Sub("one"), "summary.json"), Read(tmp.Sub("two"), "summary.json"));
}

TEST(Runner, ResumesAKilledExperimentLosingOnlyTheRunsInProgress) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();
  const std::string whole = tmp.Sub("whole");
  RunExperiment(spec, Quiet(), whole);

  const std::string out = tmp.Sub("killed");
  RunOptions first = Quiet(1);
  first.max_new_runs = 4;  // "killed" after four runs
  const ExperimentOutcome a = RunExperiment(spec, first, out);
  EXPECT_EQ(a.runs_new, 4);
  EXPECT_FALSE(a.complete);
  // A fifth run was killed in mid-training: its folder holds a checkpoint, no result.
  const Size size = SizeOf(spec, false, 0);
  RunKey fifth;
  for (size_t k = 4; k < PlanRuns(spec, size).size(); ++k) {
    fifth = PlanRuns(spec, size)[k];
    if (fifth.algo == "madqn") break;
  }
  ASSERT_EQ(fifth.algo, "madqn");
  const fs::path fifth_dir = fs::path(out) / "runs" / fifth.id;
  train::Train(TrainConfigOf(spec, size, fifth), "", (fifth_dir / "train").string(),
               {.progress = false, .stop_after = 2});
  ASSERT_TRUE(fs::exists(fifth_dir / "train" / "checkpoint" / "loop.json"));
  const auto finished_before =
      fs::last_write_time(fs::path(out) / "runs" / PlanRuns(spec, size)[0].id / "result.json");

  const ExperimentOutcome b = RunExperiment(spec, Quiet(), out);
  EXPECT_EQ(b.runs_skipped, 4);
  EXPECT_EQ(b.runs_new, 8);
  EXPECT_TRUE(b.complete);
  EXPECT_EQ(
      fs::last_write_time(fs::path(out) / "runs" / PlanRuns(spec, size)[0].id / "result.json"),
      finished_before);
  EXPECT_EQ(Read(out, "results.csv"), Read(whole, "results.csv"));
  EXPECT_EQ(Read(out, "summary.json"), Read(whole, "summary.json"));
  EXPECT_EQ(Read(out, "learning_curves.csv"), Read(whole, "learning_curves.csv"));
}

TEST(Runner, SertDqnAndSertDqnPlusShareOneTrainingWithUnchangedResults) {
  // Both train the same SERT-DQN networks (same config, same seed): the first trains, the
  // second evaluates a copy of its training. Three shards put the two runs of a seed into
  // different shards, where each trains on its own: the merged result is the same.
  TempDir tmp;
  ExperimentSpec spec = testing::TinySpec();
  spec.algorithms = {"sert-dqn+", "sert-dqn", "greedy"};
  const std::string shared = tmp.Sub("shared");
  const ExperimentOutcome o = RunExperiment(spec, Quiet(), shared);
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(o.runs_new, 12);
  EXPECT_EQ(o.trainings_shared, 4);  // 2 conditions x 2 seeds
  const fs::path runs = fs::path(shared) / "runs";
  EXPECT_EQ(ReadFile(runs / "obstacles2__sert-dqn__s1" / "train" / "run.json"),
            ReadFile(runs / "obstacles2__sert-dqn+__s1" / "train" / "run.json"));
  EXPECT_TRUE(fs::exists(runs / "obstacles2__sert-dqn__s1" / "train" / "model.safetensors"));

  std::vector<std::string> dirs;
  for (int i = 0; i < 3; ++i) {
    RunOptions o3 = Quiet();
    o3.shard = Shard{i, 3};
    dirs.push_back(tmp.Sub("shard" + std::to_string(i)));
    const ExperimentOutcome s = RunExperiment(spec, o3, dirs.back());
    EXPECT_EQ(s.trainings_shared, 0) << "shard " << i;
  }
  const std::string merged = tmp.Sub("merged");
  MergeExperiments(spec, dirs, merged, false, "test");
  for (const char* f :
       {"results.csv", "summary.json", "learning_curves.csv", "coverage_curves.csv"}) {
    EXPECT_EQ(Read(shared, f), Read(merged, f)) << f;
  }
  // A rerun finds every run finished, the shared ones included.
  const ExperimentOutcome again = RunExperiment(spec, Quiet(), shared);
  EXPECT_EQ(again.runs_skipped, 12);
  EXPECT_EQ(again.runs_new, 0);
}

TEST(Runner, ShardsMergeIntoTheUnshardedResult) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();
  RunExperiment(spec, Quiet(), tmp.Sub("whole"));
  std::vector<std::string> shards;
  for (int i = 0; i < 3; ++i) {
    RunOptions o = Quiet(1);
    o.shard = Shard{i, 3};
    shards.push_back(tmp.Sub("shard" + std::to_string(i)));
    const ExperimentOutcome s = RunExperiment(spec, o, shards.back());
    EXPECT_EQ(s.runs_total, 4);
    EXPECT_TRUE(s.complete);
  }
  const ExperimentOutcome m = MergeExperiments(spec, shards, tmp.Sub("merged"), false, "merge");
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(m.runs_total, 12);
  for (const char* f :
       {"results.csv", "summary.json", "learning_curves.csv", "coverage_curves.csv"}) {
    EXPECT_EQ(Read(tmp.Sub("merged"), f), Read(tmp.Sub("whole"), f)) << f;
  }
  // The merged runs keep their models (sert render --run works on them), not checkpoints.
  const fs::path run = fs::path(tmp.Sub("merged")) / "runs" / "obstacles0__sert-dqn__s0" / "train";
  EXPECT_TRUE(fs::exists(run / "model.safetensors"));
  EXPECT_FALSE(fs::exists(run / "checkpoint"));
  // A missing shard leaves an incomplete, but consistent, merge.
  const ExperimentOutcome part =
      MergeExperiments(spec, {shards[0], shards[2]}, tmp.Sub("part"), false, "merge");
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.runs_skipped, 8);
}

TEST(Runner, ReuseTrainingCopiesAnotherExperimentsTrainingsWithUnchangedResults) {
  // Experiment B shares one condition's training with experiment A (same overrides, same
  // seeds) but evaluates it under a comm loss; its other condition is new. With A's folder
  // given, B trains only the new condition and its results equal those of B alone.
  TempDir tmp;
  const ExperimentSpec a = testing::TinySpec();
  const std::string dir_a = tmp.Sub("a");
  RunExperiment(a, Quiet(), dir_a);
  ExperimentSpec b = testing::TinySpec();
  b.name = "tiny-b";
  b.algorithms = {"sert-dqn", "greedy"};
  b.conditions.erase(b.conditions.begin());  // keeps obstacles2
  b.conditions[0].eval_overrides = {"faults.comm_loss=[{uav = 1, start_step = 1, end_step = 3}]"};
  Condition one = b.conditions[0];
  one.key = "obstacles1";
  one.label = "1 obstacle";
  one.x = 1;
  one.overrides = {"map.obstacles=1"};
  b.conditions.push_back(one);

  RunOptions reuse = Quiet();
  reuse.reuse_training = {dir_a};
  const std::string dir_b = tmp.Sub("b");
  const ExperimentOutcome ob = RunExperiment(b, reuse, dir_b);
  EXPECT_TRUE(ob.complete);
  EXPECT_EQ(ob.runs_new, 8);
  EXPECT_EQ(ob.trainings_reused, 2);  // obstacles2's 2 seeds (the obstacles1 runs train)
  const fs::path runs = fs::path(dir_b) / "runs";
  EXPECT_EQ(ReadFile(runs / "obstacles2__sert-dqn__s1" / "train" / "model.safetensors"),
            ReadFile(fs::path(dir_a) / "runs" / "obstacles2__sert-dqn__s1" / "train" /
                     "model.safetensors"));
  EXPECT_FALSE(fs::exists(runs / "obstacles2__sert-dqn__s1" / "train" / "checkpoint"));
  EXPECT_FALSE(fs::exists(runs / "obstacles2__sert-dqn__s1" / "train.reuse-tmp"));
  EXPECT_FALSE(fs::exists(runs / "obstacles2__greedy__s1" / "train"));  // planners train nothing

  const std::string alone = tmp.Sub("alone");
  const ExperimentOutcome oc = RunExperiment(b, Quiet(), alone);
  EXPECT_EQ(oc.trainings_reused, 0);
  for (const char* f :
       {"results.csv", "summary.json", "learning_curves.csv", "coverage_curves.csv"}) {
    EXPECT_EQ(Read(dir_b, f), Read(alone, f)) << f;
  }
  // The comm loss is B's evaluation, and B's fault-free replay of the same networks on the
  // same episodes is exactly A's evaluation of them.
  for (const char* id : {"obstacles2__sert-dqn__s0", "obstacles2__sert-dqn__s1"}) {
    const json rb = json::parse(ReadFile(runs / id / "result.json"));
    const json ra = json::parse(ReadFile(fs::path(dir_a) / "runs" / id / "result.json"));
    ASSERT_TRUE(rb.contains("episodes_nofault")) << id;
    EXPECT_FALSE(ra.contains("episodes_nofault")) << id;
    ASSERT_EQ(rb["episodes_nofault"].size(), ra["episodes"].size()) << id;
    for (size_t k = 0; k < ra["episodes"].size(); ++k) {
      for (const char* m : {"coverage_time_s", "overlap_cells", "covered_fraction"}) {
        EXPECT_EQ(rb["episodes_nofault"][k][m], ra["episodes"][k][m]) << id << " " << k << m;
      }
    }
  }

  // A training of another config is not reused: A's obstacles0 trainings match no B run,
  // and B with a changed learner finds nothing to copy.
  ExperimentSpec b2 = b;
  b2.name = "tiny-b2";
  b2.overrides.push_back("learner.lr=0.00123");
  RunOptions reuse2 = Quiet();
  reuse2.reuse_training = {dir_a};
  reuse2.max_new_runs = 1;
  EXPECT_EQ(RunExperiment(b2, reuse2, tmp.Sub("b2")).trainings_reused, 0);
  // A policy bank reuses member by member: the 2-UAV member of a {2, 3} bank is A's training.
  ExperimentSpec c = testing::TinySpec();
  c.name = "tiny-bank";
  c.conditions.erase(c.conditions.begin());  // obstacles2
  c.conditions[0].overrides.push_back("fleet.uavs=3");
  c.conditions[0].eval_overrides = {"faults.failure=[{uav = 2, at_step = 3}]"};
  c.bank_fleet_sizes = {2, 3};
  c.algorithms = {"sert-dqn+", "greedy"};
  const std::string dir_c = tmp.Sub("c");
  const ExperimentOutcome occ = RunExperiment(c, reuse, dir_c);
  EXPECT_EQ(occ.trainings_reused, 2);  // fleet-2 of each seed; fleet-3 trains
  const fs::path bank = fs::path(dir_c) / "runs" / "obstacles2__sert-dqn+__s0" / "train";
  EXPECT_EQ(ReadFile(bank / "fleet-2" / "model.safetensors"),
            ReadFile(fs::path(dir_a) / "runs" / "obstacles2__sert-dqn__s0" / "train" /
                     "model.safetensors"));
  EXPECT_TRUE(fs::exists(bank / "fleet-3" / "model.safetensors"));
  EXPECT_TRUE(fs::exists(bank / "bank.json"));
  RunExperiment(c, Quiet(), tmp.Sub("c-alone"));
  for (const char* f : {"results.csv", "summary.json"}) {
    EXPECT_EQ(Read(dir_c, f), Read(tmp.Sub("c-alone"), f)) << f;
  }
  // ... and a later experiment finds the members of C's bank (fleet-3 here).
  ExperimentSpec d = testing::TinySpec();
  d.name = "tiny-three";
  d.conditions.erase(d.conditions.begin());
  d.conditions[0].overrides.push_back("fleet.uavs=3");
  d.algorithms = {"sert-dqn"};
  RunOptions from_c = Quiet();
  from_c.reuse_training = {dir_c};
  EXPECT_EQ(RunExperiment(d, from_c, tmp.Sub("d")).trainings_reused, 2);

  // A training that an earlier invocation started and did not finish (its model and result
  // gone, its checkpoint left) is replaced by the finished copy of its config, not resumed:
  // the same networks without training them again.
  RunOptions first = Quiet();
  first.max_new_runs = 1;
  const std::string dir_e = tmp.Sub("e");
  RunExperiment(b, first, dir_e);
  const fs::path run_e = fs::path(dir_e) / "runs" / "obstacles2__sert-dqn__s0";
  ASSERT_TRUE(fs::exists(run_e / "result.json"));
  ASSERT_TRUE(fs::exists(run_e / "train" / "checkpoint"));
  fs::remove(run_e / "result.json");
  fs::remove(run_e / "train" / "model.safetensors");
  EXPECT_EQ(RunExperiment(b, reuse, dir_e).trainings_reused, 2);
  EXPECT_FALSE(fs::exists(run_e / "train" / "checkpoint"));  // the copy, not a resume
  EXPECT_EQ(ReadFile(run_e / "train" / "model.safetensors"),
            ReadFile(fs::path(dir_a) / "runs" / "obstacles2__sert-dqn__s0" / "train" /
                     "model.safetensors"));
  for (const char* f : {"results.csv", "summary.json"})
    EXPECT_EQ(Read(dir_e, f), Read(dir_b, f)) << f;

  // A folder that is not an experiment's, or the output folder itself, is an input error.
  RunOptions bad = Quiet();
  bad.reuse_training = {tmp.Sub("nothing")};
  EXPECT_THROW(RunExperiment(b, bad, tmp.Sub("b3")), InputError);
  EXPECT_FALSE(fs::exists(tmp.Sub("b3")));  // refused before anything was written
  bad.reuse_training = {dir_b};
  EXPECT_THROW(RunExperiment(b, bad, dir_b), InputError);
  // So is a malformed bank.json (train::BankFleetSizes), not a bank silently skipped.
  WriteFileAtomic(fs::path(dir_c) / "runs" / "obstacles2__sert-dqn+__s0" / "train" / "bank.json",
                  "{");
  bad.reuse_training = {dir_c};
  EXPECT_THROW(RunExperiment(d, bad, tmp.Sub("d2")), InputError);
}

TEST(Runner, RefusesAFolderOfAnotherExperimentOrSize) {
  TempDir tmp;
  ExperimentSpec spec = testing::TinySpec();
  RunOptions o = Quiet();
  o.max_new_runs = 1;
  RunExperiment(spec, o, tmp.Sub("out"));
  RunOptions more_seeds = o;
  more_seeds.seeds = 3;
  try {
    RunExperiment(spec, more_seeds, tmp.Sub("out"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("seeds"));
  }
  // The same name with another config: the finished run's hash does not match.
  spec.overrides.push_back("fleet.sense_radius=2");
  EXPECT_THROW(RunExperiment(spec, o, tmp.Sub("out")), InputError);
  ExperimentSpec other = testing::TinySpec();
  other.name = "other";
  EXPECT_THROW(MergeExperiments(other, {tmp.Sub("out")}, tmp.Sub("m"), false, "x"), InputError);
  EXPECT_THROW(ExperimentNameIn(tmp.Sub("nothing")), InputError);
}

TEST(Runner, TrainEpisodesShortenEveryLearnedRunAndTheReportSaysSo) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();  // full size: 5 training episodes
  RunOptions o = Quiet();
  o.train_episodes = 2;
  const std::string out = tmp.Sub("out");
  EXPECT_TRUE(RunExperiment(spec, o, out).complete);
  const auto ej = nlohmann::json::parse(Read(out, "experiment.json"));
  EXPECT_EQ(ej["train_episodes"], 2);
  EXPECT_EQ(nlohmann::json::parse(Read(out, "summary.json"))["train_episodes"], 2);
  for (const RunKey& k : PlanRuns(spec, SizeOf(spec, false, 0, 2))) {
    if (k.algo == "greedy") continue;
    const fs::path train = fs::path(out) / "runs" / k.id / "train";
    EXPECT_EQ(train::ReadRunConfig(train.string()).train.episodes, 2) << k.id;
    const auto r = nlohmann::json::parse(ReadFile(fs::path(out) / "runs" / k.id / "result.json"));
    EXPECT_EQ(r["train_episodes"], 2) << k.id;
  }
  const std::string report = Read(out, "report.md");
  EXPECT_THAT(report, HasSubstr("| size | full with shortened training (not the paper's) |"));
  EXPECT_THAT(
      report,
      HasSubstr("| training episodes per run | 2 (--train-episodes; this size's own: 5) |"));
  // The same folder at another length is refused, naming the key; a merge keeps the length.
  RunOptions longer = Quiet();
  try {
    RunExperiment(spec, longer, out);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("train_episodes"));
  }
  const ExperimentOutcome m = MergeExperiments(spec, {out}, tmp.Sub("merged"), false, "merge");
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(Read(tmp.Sub("merged"), "results.csv"), Read(out, "results.csv"));
  o.train_episodes = -1;
  EXPECT_THROW(RunExperiment(spec, o, tmp.Sub("bad")), InputError);
}

TEST(Runner, AMissingPlotScriptIsReportedBeforeAnyRunStarts) {
  TempDir tmp;
  const ExperimentSpec spec = testing::TinySpec();
  RunOptions o = Quiet(1);
  o.plots = true;
  const std::string missing = tmp.Sub("no_such_plot.py");
  const char* saved = std::getenv("SERT_PLOT_SCRIPT");
  const std::string restore = saved != nullptr ? saved : "";
  ::setenv("SERT_PLOT_SCRIPT", missing.c_str(), 1);
  const std::string out = tmp.Sub("out");
  try {
    RunExperiment(spec, o, out);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing));
  }
  // Nothing was trained or written: the folder was not even created.
  EXPECT_FALSE(fs::exists(out));
  // A merge of a finished experiment refuses before it writes anything too.
  const std::string done = tmp.Sub("done");
  ASSERT_TRUE(RunExperiment(spec, Quiet(1), done).complete);
  try {
    MergeExperiments(spec, {done}, tmp.Sub("merged"), true, "merge");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing));
  }
  EXPECT_FALSE(fs::exists(tmp.Sub("merged")));
  if (saved != nullptr) {
    ::setenv("SERT_PLOT_SCRIPT", restore.c_str(), 1);
  } else {
    ::unsetenv("SERT_PLOT_SCRIPT");
  }
}

TEST(Runner, UnknownAlgorithmInASpecIsAnInputError) {
  TempDir tmp;
  ExperimentSpec spec = testing::TinySpec();
  spec.algorithms.push_back("alphazero");
  EXPECT_THROW(RunExperiment(spec, Quiet(), tmp.Sub("out")), InputError);
}

TEST(Evaluator, LearnedRunsWithoutFaultsFlyExactlyTheGreedyLearnedPolicy) {
  // The experiments evaluate every learned run through the fault runner (kStale); without a
  // fault schedule that must be the plain greedy policy of sert eval, episode for episode.
  TempDir tmp;
  ExperimentSpec spec = testing::TinySpec();
  spec.algorithms = {"madqn", "sert-dqn"};
  const Size size = SizeOf(spec, false, 1);
  for (const RunKey& k : PlanRuns(spec, size)) {
    SCOPED_TRACE(k.id);
    const train::RunConfig cfg = TrainConfigOf(spec, size, k);
    const std::string dir = tmp.Sub(k.id);
    train::Train(cfg, "", dir, {.progress = false});
    const auto w = world::World::Make(cfg.scenario);
    Evaluator eval(ModeOf(k.algo), dir, cfg.scenario, *w);
    train::LearnedPolicy plain(train::LoadTrainedLearner(dir, cfg, *w), k.algo);
    world::Env a(w), b(w);
    for (int e = 0; e < 3; ++e) {
      const uint64_t seed = planners::EpisodeSeed(5, e);
      const auto x = eval.Run(a, seed, nullptr).metrics;
      const auto y = planners::RunEpisode(b, plain, seed);
      EXPECT_EQ(world::ScalarMetrics(x), world::ScalarMetrics(y)) << "episode " << e;
    }
  }
}

TEST(Runner, FaultExperimentsTrainAPolicyBankAndFlySertDqnPlus) {
  TempDir tmp;
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].overrides.push_back("fleet.uavs=3");
  spec.conditions[0].eval_overrides = {
      // At a step, not after a cell count: the tiny policies may never cover the cells.
      "faults.failure=[{uav = 2, at_step = 3}]",
      "faults.comm_loss=[{uav = 1, start_step = 1, end_step = 4}]"};
  spec.bank_fleet_sizes = {2, 3};
  spec.algorithms = {"sert-dqn+", "sert-dqn", "greedy"};
  spec.metrics.push_back("uavs_failed");
  RunOptions o = Quiet();
  o.seeds = 1;
  const ExperimentOutcome out = RunExperiment(spec, o, tmp.Sub("out"));
  EXPECT_TRUE(out.complete);
  EXPECT_EQ(out.runs_diverged, 0);
  const fs::path train = fs::path(tmp.Sub("out")) / "runs" / "obstacles0__sert-dqn+__s0" / "train";
  EXPECT_TRUE(fs::exists(train / "bank.json"));
  EXPECT_TRUE(fs::exists(train / "fleet-2" / "model.safetensors"));
  EXPECT_TRUE(fs::exists(train / "fleet-3" / "model.safetensors"));
  const std::string csv = Read(tmp.Sub("out"), "results.csv");
  EXPECT_THAT(csv, HasSubstr("predicted_cells"));
  EXPECT_THAT(csv, HasSubstr(",sert-dqn+,"));
  const auto summary = nlohmann::json::parse(Read(tmp.Sub("out"), "summary.json"));
  for (const auto& cell : summary["cells"]) {
    if (cell["algo"] == kLowerBound) continue;
    EXPECT_EQ(cell["metrics"]["uavs_failed"]["mean"], 1.0) << cell["algo"];
  }
  EXPECT_THAT(Read(tmp.Sub("out"), "report.md"), ::testing::Not(HasSubstr("**Missing")));
  // Which networks each UAV flew, per episode.
  EXPECT_THAT(csv, HasSubstr("networks_uav0"));
  // The paired baseline: the same networks on the same episodes without the faults.
  const auto r = nlohmann::json::parse(
      ReadFile(fs::path(tmp.Sub("out")) / "runs" / "obstacles0__sert-dqn__s0" / "result.json"));
  ASSERT_EQ(r["episodes_nofault"].size(), r["episodes"].size());
  EXPECT_EQ(r["episodes_nofault"][0]["episode_seed"], r["episodes"][0]["episode_seed"]);
  EXPECT_FALSE(r["episodes_nofault"][0].contains("uavs_failed"));  // the paired columns only
  const auto& paired = summary["paired"];
  ASSERT_EQ(paired["plus_vs_stale"].size(), 1u);
  // SERT-DQN+ and SERT-DQN of a seed train alike: without faults they fly identically.
  EXPECT_EQ(paired["plus_vs_stale"][0]["same_without_faults"], 1.0);
  EXPECT_EQ(paired["plus_vs_stale"][0]["metrics"]["coverage_time_s"]["n"], 2);
  EXPECT_EQ(paired["faults_vs_nofault"].size(), 3u);
  const std::string report = Read(tmp.Sub("out"), "report.md");
  EXPECT_THAT(report, HasSubstr("## Paired comparisons"));
  EXPECT_THAT(report, HasSubstr("SERT-DQN+ − SERT-DQN under the faults"));
  EXPECT_THAT(report, HasSubstr("mission_time_s"));
}

TEST(PathRecorder, RecordsStartsMovesCommLossAndFailures) {
  world::ScenarioConfig cfg;
  cfg.area.width_m = 1000;
  cfg.area.height_m = 1000;
  cfg.map.obstacles = 2;
  cfg.fleet.uavs = 3;
  cfg.faults.comm_loss = {{1, 2, 4}};
  cfg.faults.failure = {{2, -1, 3}};
  const auto w = world::World::Make(cfg);
  world::Env env(w);
  auto greedy = planners::MakePlanner("greedy", *w);
  PathRecorder rec;
  const auto m = planners::RunEpisode(env, *greedy, 11, &rec);
  rec.SetMetrics(m);
  const nlohmann::json j = rec.ToJson();
  EXPECT_EQ(j["rows"], 5);
  EXPECT_EQ(j["obstacles"].size(), 2u);
  ASSERT_EQ(j["uavs"].size(), 3u);
  // UAV 1 flies every step; its link is down at steps 2 and 3 (connected[k]: the link when
  // it left cells[k], i.e. at step k).
  const auto& u1 = j["uavs"][1];
  EXPECT_EQ(u1["cells"].size(), static_cast<size_t>(m.steps) + 1);
  EXPECT_EQ(u1["connected"][0], 1);
  EXPECT_EQ(u1["connected"][1], 1);
  EXPECT_EQ(u1["connected"][2], 0);
  EXPECT_EQ(u1["connected"][3], 0);
  EXPECT_EQ(u1["connected"][4], 1);
  EXPECT_EQ(u1["failed_step"], -1);
  // UAV 2 fails after covering three cells: it made three moves at least, then stops.
  const auto& u2 = j["uavs"][2];
  EXPECT_GE(u2["failed_step"].get<int>(), 2);
  EXPECT_EQ(u2["cells"].size(), u2["failed_step"].get<size_t>() + 2);
  EXPECT_EQ(j["metrics"]["uavs_failed"], 1.0);
  // Consecutive cells are neighbours or the same cell (a blocked move).
  for (const auto& u : j["uavs"]) {
    for (size_t k = 1; k < u["cells"].size(); ++k) {
      const int d = std::abs(u["cells"][k][0].get<int>() - u["cells"][k - 1][0].get<int>()) +
                    std::abs(u["cells"][k][1].get<int>() - u["cells"][k - 1][1].get<int>());
      EXPECT_LE(d, 1);
    }
  }
}

}  // namespace
}  // namespace sert::experiments
