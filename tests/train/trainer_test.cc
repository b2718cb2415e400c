// The training loop and its run directory (issue 3, "agents and train"): the files a run
// writes, the refusal to overwrite a run, exact resume from a checkpoint, and divergence.
#include "sert/train/trainer.h"

#include <gtest/gtest.h>

#include <set>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "sert/agents/learner.h"
#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/replay/transition_store.h"
#include "sert/core/safetensors.h"
#include "sert/world/world.h"
#include "train_test_util.h"

namespace sert::train {
namespace {

namespace fs = std::filesystem;
using testing::LoadCheckpointReplay;
using testing::Lines;
using testing::Slurp;
using testing::Split;
using testing::TempDir;
using testing::TinyRun;

using testing::Quiet;

const std::vector<std::string> kCurveColumns = {
    "episode",          "steps",  "return",  "coverage_time_s", "overlap_cells",     "success",
    "covered_fraction", "lb_gap", "epsilon", "primary_loss",    "intermediate_loss", "train_steps"};

TEST(TrainerTest, WritesTheRunDirectory) {
  TempDir tmp;
  const std::string run = tmp.Sub("run");
  const RunConfig cfg = TinyRun("sert-dqn");
  const TrainOutcome out = Train(cfg, "", run, Quiet());
  EXPECT_TRUE(out.finished);
  EXPECT_EQ(out.episodes_done, cfg.train.episodes);
  EXPECT_GE(out.wall_s, 0);
  EXPECT_GE(out.success_rate_last100, 0);
  EXPECT_LE(out.success_rate_last100, 1);

  const fs::path dir(run);
  for (const char* f :
       {"config.toml", "run.json", "learning_curve.csv", "model.safetensors",
        "checkpoint/learner.safetensors", "checkpoint/replay.bin", "checkpoint/loop.json"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "checkpoint.tmp"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.old"));

  // config.toml: the fully resolved config, re-readable and identical when re-serialised.
  const std::string toml = Slurp(dir / "config.toml");
  const RunConfig back = ReadRunConfig(run);
  EXPECT_EQ(config::ToToml(back), toml);
  EXPECT_EQ(config::ToToml(back), config::ToToml(cfg));
  EXPECT_EQ(back.learner.algo, "sert-dqn");
  EXPECT_EQ(back.learner.hidden, cfg.learner.hidden);
  EXPECT_EQ(back.train.seed, cfg.train.seed);
  EXPECT_DOUBLE_EQ(back.learner.tau, cfg.learner.tau);

  // run.json
  const auto j = nlohmann::json::parse(Slurp(dir / "run.json"));
  EXPECT_EQ(j.at("algo"), "sert-dqn");
  EXPECT_EQ(j.at("seed"), 3);
  EXPECT_EQ(j.at("status"), "finished");
  EXPECT_EQ(j.at("episodes_done"), cfg.train.episodes);
  EXPECT_EQ(j.at("uavs"), 2);
  EXPECT_EQ(j.at("rows"), 4);
  EXPECT_EQ(j.at("cols"), 4);
  EXPECT_GT(j.at("env_steps").get<long long>(), 0);
  EXPECT_EQ(j.at("config_hash"), fmt::format("{:016x}", config::Fnv1a(toml)));

  // learning_curve.csv: header + one row per episode, finite numbers.
  const auto lines = Lines(Slurp(dir / "learning_curve.csv"));
  ASSERT_EQ(lines.size(), static_cast<size_t>(cfg.train.episodes + 1));
  const auto header = Split(lines[0]);
  for (const std::string& c : kCurveColumns) {
    EXPECT_NE(std::find(header.begin(), header.end(), c), header.end()) << c;
  }
  auto col = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  double prev_eps = 2;
  long long prev_train = -1;
  int trained_rows = 0;
  for (size_t r = 1; r < lines.size(); ++r) {
    const auto f = Split(lines[r]);
    ASSERT_EQ(f.size(), header.size()) << lines[r];
    EXPECT_EQ(f[col("episode")], std::to_string(r - 1));
    for (size_t k = 0; k < f.size(); ++k) {
      if (f[k].empty()) {
        // Only the losses may be empty: before learning_starts nothing trained.
        EXPECT_TRUE(header[k] == "primary_loss" || header[k] == "intermediate_loss")
            << header[k] << " empty in row " << r;
        continue;
      }
      const double v = std::stod(f[k]);
      EXPECT_TRUE(std::isfinite(v)) << header[k] << " = " << f[k];
    }
    const double eps = std::stod(f[col("epsilon")]);
    EXPECT_LE(eps, prev_eps);
    EXPECT_GE(eps, cfg.learner.epsilon_end - 1e-9);
    prev_eps = eps;
    const long long ts = std::stoll(f[col("train_steps")]);
    EXPECT_GE(ts, prev_train);
    prev_train = ts;
    const std::string success = f[col("success")];
    EXPECT_TRUE(success == "0" || success == "1");
    if (!f[col("primary_loss")].empty()) {
      ++trained_rows;
      EXPECT_FALSE(f[col("intermediate_loss")].empty()) << "SERT-DQN logs both losses";
    }
    EXPECT_GT(std::stoi(f[col("steps")]), 0);
  }
  EXPECT_GE(trained_rows, cfg.train.episodes - 1);
  EXPECT_GT(prev_train, 0);

  // The model carries the run's metadata and loads into a learner of the run's config.
  const SafetensorsFile model = ReadSafetensors(dir / "model.safetensors");
  EXPECT_EQ(model.metadata.at("algo"), "sert-dqn");
  EXPECT_EQ(model.metadata.at("config_hash"), j.at("config_hash").get<std::string>());
  const auto world = world::World::Make(back.scenario);
  const auto learner = agents::MakeLearner(back.learner, back.replay, *world, 0, 1);
  EXPECT_NO_THROW(learner->LoadModel((dir / "model.safetensors").string()));
  // The checkpoint's loop state matches the run.
  const auto loop = nlohmann::json::parse(Slurp(dir / "checkpoint/loop.json"));
  EXPECT_EQ(loop.at("episode"), cfg.train.episodes);
  EXPECT_EQ(loop.at("env_steps"), j.at("env_steps"));
}

TEST(TrainerTest, MadqnLogsNoIntermediateLoss) {
  TempDir tmp;
  RunConfig cfg = TinyRun("madqn");
  cfg.train.episodes = 3;
  Train(cfg, "", tmp.Sub("run"), Quiet());
  const auto lines = Lines(Slurp(fs::path(tmp.Sub("run")) / "learning_curve.csv"));
  ASSERT_EQ(lines.size(), 4u);
  const auto header = Split(lines[0]);
  const size_t p =
      static_cast<size_t>(std::find(header.begin(), header.end(), "primary_loss") - header.begin());
  const size_t q = static_cast<size_t>(
      std::find(header.begin(), header.end(), "intermediate_loss") - header.begin());
  const auto last = Split(lines.back());
  EXPECT_FALSE(last[p].empty());
  EXPECT_TRUE(last[q].empty());
}

TEST(TrainerTest, ASecondTrainIntoTheSameDirectoryIsAnInputError) {
  TempDir tmp;
  const std::string run = tmp.Sub("run");
  RunConfig cfg = TinyRun();
  cfg.train.episodes = 1;
  Train(cfg, "", run, Quiet());
  const std::string before = Slurp(fs::path(run) / "learning_curve.csv");
  try {
    Train(cfg, "", run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(run), std::string::npos) << e.what();
  }
  EXPECT_EQ(Slurp(fs::path(run) / "learning_curve.csv"), before);  // the run is untouched
}

// Train validates the config it will save (Resume reads it back through the same schema).
TEST(TrainerTest, AnOutOfRangeConfigIsRejectedBeforeAnythingIsWritten) {
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.learner.lr = 1e6;  // lr is in [0, 1]
  const std::string run = tmp.Sub("run");
  try {
    Train(cfg, "", run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lr"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(run) / "config.toml"));
}

TEST(TrainerTest, DemonstrationsFromAnExactPlannerPastItsLimitsFailBeforeAnythingIsWritten) {
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.scenario = PresetRunConfig("paper-large", "strong").scenario;  // 15 x 15: 220 free cells
  cfg.learner.demonstrations = "optimal-online";
  const std::string run = tmp.Sub("run");
  try {
    Train(cfg, "", run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("learner.demonstrations = \"optimal-online\": the exact "
                                         "search (planner 'optimal-online') handles at most 36"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(run));
}

TEST(TrainerTest, TheRunsWallTimeCountsDemonstrationsAndPretraining) {
  // run.json's wall_s is the whole run's; setup_wall_s, the part before the first training
  // episode (demonstrations and pre-training), is inside it and survives a resume.
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 20;
  cfg.learner.pretrain_steps = 200;
  cfg.train.checkpoint_every = 1;
  const std::string run = tmp.Sub("run");
  TrainOptions stop = Quiet();
  stop.stop_after = 1;
  ASSERT_FALSE(Train(cfg, "", run, stop).finished);
  const auto first = nlohmann::json::parse(Slurp(fs::path(run) / "run.json"));
  ASSERT_TRUE(first.contains("setup_wall_s"));
  const double setup = first["setup_wall_s"].get<double>();
  EXPECT_GT(setup, 0);
  EXPECT_GE(first["wall_s"].get<double>(), setup);
  ASSERT_TRUE(Resume(run, Quiet()).finished);
  const auto last = nlohmann::json::parse(Slurp(fs::path(run) / "run.json"));
  EXPECT_EQ(last["setup_wall_s"].get<double>(), setup);  // restored from the checkpoint
  EXPECT_GE(last["wall_s"].get<double>(), first["wall_s"].get<double>());
}

TEST(TrainerTest, WithTheWholeMixThePlannerFliesEveryTrainingEpisode) {
  // expert_mix = 1: each training episode is the planner's own episode on that seed, and the
  // learner's greedy choice never flies.
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 1;
  cfg.learner.expert_mix = 1;
  const std::string run = tmp.Sub("run");
  ASSERT_TRUE(Train(cfg, "", run, Quiet()).finished);
  const auto lines = Lines(Slurp(fs::path(run) / "learning_curve.csv"));
  ASSERT_EQ(lines.size(), static_cast<size_t>(cfg.train.episodes) + 1);
  auto world = world::World::Make(cfg.scenario);
  world::Env env(world);
  auto greedy = planners::MakePlanner("greedy", *world);
  for (int k = 0; k < cfg.train.episodes; ++k) {
    const world::EpisodeMetrics m = planners::RunEpisode(
        env, *greedy, planners::EpisodeSeed(static_cast<uint64_t>(cfg.train.seed), k));
    const auto fields = Split(lines[static_cast<size_t>(k) + 1], ',');
    EXPECT_EQ(fields[1], std::to_string(m.steps)) << "episode " << k;
    EXPECT_EQ(fields[4], std::to_string(m.overlap_cells)) << "episode " << k;
  }
}

TEST(TrainerTest, WithExpertLabelsEveryStepTheLearnerFliesKeepsThePlannersMove) {
  // expert_labels: the learner flies (its ε-greedy moves), and every alive UAV-step in the
  // replay's ring is labelled with greedy's move there, which the learner's exploration
  // often does not fly.
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 1;
  cfg.learner.expert_labels = true;
  const std::string run = tmp.Sub("run");
  ASSERT_FALSE(Train(cfg, "", run, Quiet(2)).finished);  // stopped with a checkpoint
  auto world = world::World::Make(cfg.scenario);
  replay::TransitionStore store(world->rows(), world->cols(), world->num_uavs(),
                                cfg.replay.capacity, world::ObsKind::kLocal);
  LoadCheckpointReplay(run, store);
  int labelled = 0, differ = 0;
  for (int64_t g = store.ring_begin(); g < store.capacity_groups(); ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    for (int u = 0; u < store.uavs(); ++u) {
      if (!store.Alive(g, u)) continue;
      EXPECT_TRUE(store.Expert(g, u)) << "group " << g << " UAV " << u;
      EXPECT_NE(store.LegalMask(g, u) >> store.ExpertAction(g, u) & 1, 0);
      ++labelled;
      differ += store.ExpertAction(g, u) != store.Action(g, u) ? 1 : 0;
    }
  }
  EXPECT_GT(labelled, 20);
  EXPECT_GT(differ, 0) << "the learner flew every label";
  // Without the key nothing in the ring is labelled.
  cfg.learner.expert_labels = false;
  const std::string plain = tmp.Sub("plain");
  ASSERT_FALSE(Train(cfg, "", plain, Quiet(2)).finished);
  LoadCheckpointReplay(plain, store);
  for (int64_t g = store.ring_begin(); g < store.capacity_groups(); ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    for (int u = 0; u < store.uavs(); ++u) EXPECT_FALSE(store.Expert(g, u));
  }
}

TEST(TrainerTest, ResumeWithoutARunIsAnInputError) {
  TempDir tmp;
  // Not a run directory at all.
  EXPECT_THROW(Resume(tmp.Sub("nothing"), Quiet()), InputError);
  fs::create_directories(tmp.Sub("empty"));
  EXPECT_THROW(Resume(tmp.Sub("empty"), Quiet()), InputError);
}

// A run killed before its first checkpoint (issue 12) can be resumed, and restarted into the
// same folder, with the result of an uninterrupted run.
TEST(TrainerTest, ARunStoppedBeforeItsFirstCheckpointResumesAndRestarts) {
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.train.episodes = 4;
  cfg.train.checkpoint_every = 3;
  const std::string straight = tmp.Sub("straight");
  Train(cfg, "", straight, Quiet());
  const std::string run = tmp.Sub("run");
  const TrainOutcome out = Train(cfg, "", run, Quiet(1));
  EXPECT_FALSE(out.finished);
  EXPECT_EQ(out.episodes_done, 1);
  EXPECT_FALSE(fs::exists(fs::path(run) / "checkpoint"));
  EXPECT_TRUE(Resume(run, Quiet()).finished);
  EXPECT_EQ(Slurp(fs::path(run) / "learning_curve.csv"),
            Slurp(fs::path(straight) / "learning_curve.csv"));
  EXPECT_TRUE(Slurp(fs::path(run) / "model.safetensors") ==
              Slurp(fs::path(straight) / "model.safetensors"));
  const std::string again = tmp.Sub("again");
  Train(cfg, "", again, Quiet(1));
  EXPECT_TRUE(Train(cfg, "", again, Quiet()).finished);  // restarted into the same --out
  EXPECT_TRUE(Slurp(fs::path(again) / "model.safetensors") ==
              Slurp(fs::path(straight) / "model.safetensors"));
}

// THE key property: stop early, resume, and end with exactly the uninterrupted result.
void ExpectResumeIsExact(const RunConfig& cfg, const std::vector<int>& stops) {
  TempDir tmp;
  const std::string straight = tmp.Sub("straight");
  const TrainOutcome full = Train(cfg, "", straight, Quiet());
  ASSERT_TRUE(full.finished);

  const std::string split = tmp.Sub("split");
  int expected_done = 0;
  for (size_t k = 0; k < stops.size(); ++k) {
    const TrainOutcome part =
        k == 0 ? Train(cfg, "", split, Quiet(stops[k])) : Resume(split, Quiet(stops[k]));
    // Each invocation starts from the last checkpoint and runs `stop` episodes.
    const int start = expected_done - expected_done % cfg.train.checkpoint_every;
    expected_done = std::min(cfg.train.episodes, (k == 0 ? 0 : start) + stops[k]);
    EXPECT_EQ(part.episodes_done, expected_done) << "invocation " << k;
    EXPECT_FALSE(part.finished);
    EXPECT_FALSE(fs::exists(fs::path(split) / "model.safetensors"));
  }
  const TrainOutcome rest = Resume(split, Quiet());
  EXPECT_TRUE(rest.finished);
  EXPECT_EQ(rest.episodes_done, cfg.train.episodes);
  EXPECT_EQ(rest.success_rate_last100, full.success_rate_last100);

  const std::string curve_a = Slurp(fs::path(straight) / "learning_curve.csv");
  const std::string curve_b = Slurp(fs::path(split) / "learning_curve.csv");
  EXPECT_EQ(curve_b, curve_a) << cfg.learner.algo;
  EXPECT_TRUE(Slurp(fs::path(split) / "model.safetensors") ==
              Slurp(fs::path(straight) / "model.safetensors"))
      << cfg.learner.algo << ": the resumed model differs";
  EXPECT_TRUE(Slurp(fs::path(split) / "checkpoint/learner.safetensors") ==
              Slurp(fs::path(straight) / "checkpoint/learner.safetensors"));
  EXPECT_TRUE(Slurp(fs::path(split) / "checkpoint/replay.bin") ==
              Slurp(fs::path(straight) / "checkpoint/replay.bin"));
  EXPECT_EQ(Slurp(fs::path(split) / "config.toml"), Slurp(fs::path(straight) / "config.toml"));
  auto a = nlohmann::json::parse(Slurp(fs::path(straight) / "run.json"));
  auto b = nlohmann::json::parse(Slurp(fs::path(split) / "run.json"));
  for (const char* timing : {"wall_s", "setup_wall_s"}) {
    a.erase(timing);
    b.erase(timing);
  }
  EXPECT_EQ(a, b);
}

class ResumeTest : public ::testing::TestWithParam<std::string> {};

INSTANTIATE_TEST_SUITE_P(Algos, ResumeTest, ::testing::Values("sert-dqn", "madqn", "qmix", "vdn"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

TEST_P(ResumeTest, ResumedRunEqualsAnUninterruptedOne) {
  RunConfig cfg = TinyRun(GetParam());
  // 6 episodes, checkpoints every 2: stop after 3 (the 3rd episode is lost and redone).
  ExpectResumeIsExact(cfg, {3});
}

TEST(ResumeTest, ExpertMixedTrainingIsExactOnResume) {
  // learner.expert_mix: the greedy planner flies half the UAV-steps (its own random back-offs
  // and the mixture draws come from each episode's seed).
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 2;
  cfg.learner.expert_mix = 0.5;
  cfg.learner.expert_mix_steps = 60;
  ExpectResumeIsExact(cfg, {3});
}

TEST(ResumeTest, ExpertLabelledTrainingIsExactOnResume) {
  // learner.expert_labels: the greedy planner labels every UAV-step (its back-offs draw from
  // each episode's seed), beside expert_mix's flown steps.
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 2;
  cfg.learner.expert_labels = true;
  cfg.learner.expert_mix = 0.25;
  ExpectResumeIsExact(cfg, {3});
}

TEST(ResumeTest, SeveralInterruptionsAndSchedules) {
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.train.episodes = 7;
  cfg.train.checkpoint_every = 1;
  cfg.learner.lambda_schedule = true;
  cfg.learner.lambda_steps = 50;
  cfg.learner.epsilon_schedule = "exponential";
  cfg.learner.epsilon_decay = 0.99;
  cfg.learner.intermediate_trains_primary = true;
  cfg.train.threads = 1;
  ExpectResumeIsExact(cfg, {2, 1, 3});
}

TEST(ResumeTest, ReplayWrapsAroundBeforeTheCheckpoint) {
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.replay.capacity = 64;  // 32 steps of 2 UAVs: the ring wraps within two episodes
  cfg.train.episodes = 5;
  cfg.train.checkpoint_every = 2;
  ExpectResumeIsExact(cfg, {3});
}

TEST(ResumeTest, AFinishedRunResumesToTheSameResult) {
  TempDir tmp;
  RunConfig cfg = TinyRun("vdn");
  cfg.train.episodes = 2;
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet());
  const std::string model = Slurp(fs::path(run) / "model.safetensors");
  const std::string curve = Slurp(fs::path(run) / "learning_curve.csv");
  const TrainOutcome again = Resume(run, Quiet());
  EXPECT_TRUE(again.finished);
  EXPECT_EQ(again.episodes_done, 2);
  EXPECT_TRUE(Slurp(fs::path(run) / "model.safetensors") == model);
  EXPECT_EQ(Slurp(fs::path(run) / "learning_curve.csv"), curve);
}

// The seed decides the run: same seed, same result; another seed, another one.
TEST(TrainerTest, SeedDeterminesTheRun) {
  TempDir tmp;
  RunConfig cfg = TinyRun("qmix");
  cfg.train.episodes = 3;
  Train(cfg, "", tmp.Sub("a"), Quiet());
  cfg.train.threads = 1;  // the thread count does not change results
  Train(cfg, "", tmp.Sub("b"), Quiet());
  cfg.train.seed = 4;
  Train(cfg, "", tmp.Sub("c"), Quiet());
  auto model = [&](const char* r) { return Slurp(fs::path(tmp.Sub(r)) / "model.safetensors"); };
  auto curve = [&](const char* r) { return Slurp(fs::path(tmp.Sub(r)) / "learning_curve.csv"); };
  // The thread count is part of the config (and of its hash in the metadata), not of the
  // result: the tensors are identical.
  auto tensors = [&](const char* r) {
    std::map<std::string, std::vector<float>> out;
    for (const auto& [name, t] :
         ReadSafetensors(fs::path(tmp.Sub(r)) / "model.safetensors").tensors) {
      out[name] = t.ToF32();
    }
    return out;
  };
  EXPECT_EQ(tensors("a"), tensors("b"));
  EXPECT_EQ(curve("a"), curve("b"));
  EXPECT_NE(tensors("a"), tensors("c"));
  EXPECT_NE(curve("a"), curve("c"));
  EXPECT_FALSE(model("a") == model("c"));
}

// A NaN/Inf loss stops training with a NumericError naming the network and the step; the
// last good checkpoint stays intact and loadable.
TEST(TrainerTest, DivergenceStopsWithNumericErrorAndKeepsTheLastGoodCheckpoint) {
  TempDir tmp;
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.scenario.fleet.endurance_s = 150;  // ≤ 15 steps: three episodes before training starts
  cfg.learner.learning_starts = 90;
  // Rewards of 1e20 per step: the first TD loss, (Q − 1e20)², overflows float.
  cfg.scenario.rewards.preset = "custom";
  cfg.scenario.rewards.step = 1e20;
  cfg.train.episodes = 200;
  cfg.train.checkpoint_every = 1;
  const std::string run = tmp.Sub("run");
  std::string message;
  try {
    Train(cfg, "", run, Quiet());
    FAIL() << "training did not diverge";
  } catch (const NumericError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("network"), std::string::npos) << message;
  EXPECT_NE(message.find("step"), std::string::npos) << message;
  const fs::path dir(run);
  EXPECT_FALSE(fs::exists(dir / "model.safetensors"));
  ASSERT_TRUE(fs::exists(dir / "checkpoint/loop.json"));
  const auto loop = nlohmann::json::parse(Slurp(dir / "checkpoint/loop.json"));
  const int episode = loop.at("episode").get<int>();
  EXPECT_GE(episode, 2);  // training starts in the third episode
  EXPECT_LT(episode, cfg.train.episodes);
  // The checkpoint parses and holds finite parameters.
  const SafetensorsFile state = ReadSafetensors(dir / "checkpoint/learner.safetensors");
  for (const auto& [name, t] : state.tensors) {
    for (float v : t.ToF32()) ASSERT_TRUE(std::isfinite(v)) << name;
  }
  const RunConfig back = ReadRunConfig(run);
  const auto world = world::World::Make(back.scenario);
  const auto learner = agents::MakeLearner(back.learner, back.replay, *world, 0, 1);
  EXPECT_NO_THROW(learner->LoadState((dir / "checkpoint/learner.safetensors").string()));
  // The curve holds the checkpointed episodes; run.json says what happened.
  const auto lines = Lines(Slurp(dir / "learning_curve.csv"));
  EXPECT_EQ(lines.size(), static_cast<size_t>(episode + 1));
  const auto j = nlohmann::json::parse(Slurp(dir / "run.json"));
  EXPECT_EQ(j.at("status"), "diverged");
  EXPECT_EQ(j.at("error").get<std::string>(), message);
  EXPECT_NE(message.find("checkpoint (episode " + std::to_string(episode) + ")"), std::string::npos)
      << message;
  // Resume runs from the checkpoint and diverges the same way (the run is deterministic).
  try {
    Resume(run, Quiet());
    ADD_FAILURE() << "the resumed run did not diverge";
  } catch (const NumericError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir / "checkpoint/loop.json")).at("episode"), episode);
}

TEST(TrainerTest, ReadRunConfigNamesTheMissingFile) {
  TempDir tmp;
  try {
    ReadRunConfig(tmp.Sub("none"));
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("config.toml"), std::string::npos) << e.what();
  }
}

// A checkpoint interrupted between its two renames leaves checkpoint.old: Resume uses it.
TEST(TrainerTest, ResumeFindsACheckpointLeftAsideByAnInterruptedSwap) {
  TempDir tmp;
  RunConfig cfg = TinyRun("madqn");
  cfg.train.episodes = 4;
  const std::string straight = tmp.Sub("straight");
  Train(cfg, "", straight, Quiet());
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet(3));  // checkpoint at 2
  fs::rename(fs::path(run) / "checkpoint", fs::path(run) / "checkpoint.old");
  const TrainOutcome out = Resume(run, Quiet());
  EXPECT_TRUE(out.finished);
  EXPECT_TRUE(Slurp(fs::path(run) / "model.safetensors") ==
              Slurp(fs::path(straight) / "model.safetensors"));
  EXPECT_FALSE(fs::exists(fs::path(run) / "checkpoint.old"));
}

TEST(TrainerTest, ACorruptCheckpointIsAnInputErrorNamingTheFile) {
  TempDir tmp;
  RunConfig cfg = TinyRun("vdn");
  cfg.train.episodes = 4;
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet(2));
  const fs::path learner = fs::path(run) / "checkpoint/learner.safetensors";
  const std::string bytes = Slurp(learner);
  WriteFileAtomic(learner, std::string_view(bytes).substr(0, bytes.size() / 2));
  try {
    Resume(run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("learner.safetensors"), std::string::npos) << e.what();
  }
  WriteFileAtomic(learner, bytes);
  const fs::path replay = fs::path(run) / "checkpoint/replay.bin";
  const std::string rbytes = Slurp(replay);
  WriteFileAtomic(replay, std::string_view(rbytes).substr(0, rbytes.size() / 3));
  try {
    Resume(run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("replay.bin"), std::string::npos) << e.what();
  }
  WriteFileAtomic(replay, rbytes);
  const fs::path loop = fs::path(run) / "checkpoint/loop.json";
  WriteFileAtomic(loop, "{\"episode\": 2");
  try {
    Resume(run, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("loop.json"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(TrainerTest, AFleetDrawnPerEpisodeTrainsOnTheUavsThatFly) {
  // fleet.fly_min: 4 slots, 1 to 4 of them flying per episode. The shared network trains
  // from the first steps, when some slots have never flown (their own-buffer draws are
  // shared ones), and the ring holds episodes of several fleet sizes.
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.scenario.area.width_m = 1200;
  cfg.scenario.area.height_m = 1200;
  cfg.scenario.fleet.uavs = 4;
  cfg.scenario.fleet.fly_min = 1;
  cfg.learner.shared_network = true;
  cfg.learner.uav_id_input = false;
  cfg.learner.learning_starts = 4;
  cfg.train.episodes = 8;
  const std::string run = tmp.Sub("run");
  ASSERT_FALSE(Train(cfg, "", run, Quiet(6)).finished);  // stopped with a checkpoint
  auto world = world::World::Make(cfg.scenario);
  replay::TransitionStore store(world->rows(), world->cols(), world->num_uavs(),
                                cfg.replay.capacity, world::ObsKind::kLocal);
  LoadCheckpointReplay(run, store);
  std::set<int> fleets;  // UAVs alive in each episode's first group
  bool start = true;     // the ring is written in order: an episode follows a final group
  for (int64_t g = store.ring_begin(); g < store.capacity_groups(); ++g) {
    const bool transition = store.IsTransitionGroup(g);
    if (transition && start) {
      int alive = 0;
      for (int u = 0; u < store.uavs(); ++u) alive += store.Alive(g, u) ? 1 : 0;
      fleets.insert(alive);
    }
    start = !transition;
  }
  EXPECT_GE(fleets.size(), 2u);
  EXPECT_EQ(fleets.count(0), 0u);
  EXPECT_EQ(ReadRunConfig(run).scenario.fleet.fly_min, 1);
  // Same seed, same fleets: a resumed run ends as an uninterrupted one.
  ExpectResumeIsExact(cfg, {6});

  // Per-UAV networks learn from their own UAV's flights: refused in one line.
  cfg.learner.shared_network = false;
  cfg.learner.uav_id_input = true;
  try {
    Train(cfg, "", tmp.Sub("per-uav"), Quiet());
    FAIL() << "per-UAV networks with fleet.fly_min accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("learner.shared_network must be true"), std::string::npos)
        << e.what();
  }
}

TEST(TrainerTest, GridSidesTrainOneRunOnGridsOfSeveralSizes) {
  // train.grid_sides: each episode (demonstrations too) flies one of the sides, drawn from its
  // seed; the replay holds each snapshot on its own grid, and a resumed run ends as an
  // uninterrupted one.
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.learner.observation = "window";
  cfg.learner.window_radius = 2;
  cfg.learner.coarse_radius = 1;
  cfg.learner.shared_network = true;
  cfg.learner.mixer_state = "summary";
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 10;
  cfg.train.grid_sides = {4, 6, 5};
  cfg.train.episodes = 8;
  const std::string run = tmp.Sub("run");
  ASSERT_FALSE(Train(cfg, "", run, Quiet(6)).finished);
  replay::TransitionStore store(6, 6, 2, cfg.replay.capacity, world::ObsKind::kLocal,
                                cfg.learner.Frame(), false, true);
  LoadCheckpointReplay(run, store);
  std::set<int> demo_sides, ring_sides;
  for (int64_t g = 0; g < store.capacity_groups(); ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    EXPECT_EQ(store.Rows(g, 0), store.Cols(g, 0));
    (store.IsDemo(g) ? demo_sides : ring_sides).insert(store.Rows(g, 0));
  }
  EXPECT_EQ(demo_sides, (std::set<int>{4, 5, 6}));
  EXPECT_GE(ring_sides.size(), 2u);
  ExpectResumeIsExact(cfg, {6});
  // A side out of range is one line; so is an exact teacher past its limits on any side,
  // before anything is written.
  cfg.train.grid_sides = {4, 1};
  EXPECT_THROW(Train(cfg, "", tmp.Sub("bad"), Quiet()), InputError);
  cfg.train.grid_sides = {4, 14};
  cfg.learner.demonstrations = "optimal-online";
  const std::string exact = tmp.Sub("exact");
  try {
    Train(cfg, "", exact, Quiet());
    FAIL() << "an exact teacher on 14 x 14 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("learner.demonstrations = \"optimal-online\""),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(fs::path(exact) / "config.toml"));
}

}  // namespace sert::train
