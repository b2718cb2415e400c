// Evaluation of a trained run (train/evaluate.h): LoadTrainedLearner rebuilds the learner
// from the run directory, LearnedPolicy rolls out its greedy policy through the planners'
// runner (planners::RunEpisode), and a mismatched scenario or a missing model is an
// InputError naming the file.
#include "sert/train/evaluate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "sert/core/error.h"
#include "sert/planners/rollout.h"
#include "sert/train/eval_policy.h"
#include "sert/train/trainer.h"
#include "sert/world/env.h"
#include "sert/world/world.h"
#include "train_test_util.h"

namespace sert::train {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::TinyRun;

using testing::Quiet;

// Records the moves of a policy and checks them against the legal masks.
class CheckedPolicy : public world::Policy {
 public:
  explicit CheckedPolicy(world::Policy& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  void BeginEpisode(const world::Env& env, uint64_t seed) override {
    inner_.BeginEpisode(env, seed);
  }
  world::Move Act(const world::Env& env, int uav) override {
    const world::Move m = inner_.Act(env, uav);
    EXPECT_TRUE((env.LegalMask(uav) >> static_cast<int>(m)) & 1);
    moves.push_back(m);
    return m;
  }
  void EndStep(const world::Env& env) override { inner_.EndStep(env); }
  std::vector<world::Move> moves;

 private:
  world::Policy& inner_;
};

// A 2-episode tiny run of one window-frame network shared by the UAVs, with `tweak` applied to
// its learner, trained under `tmp`; returns its config as read back, and the directory in `run`.
RunConfig TrainSharedWindowRun(TempDir& tmp,
                               const std::function<void(agents::LearnerConfig&)>& tweak,
                               std::string& run) {
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.train.episodes = 2;
  cfg.learner.observation = "window";
  cfg.learner.shared_network = true;
  tweak(cfg.learner);
  run = tmp.Sub("run");
  Train(cfg, "", run, Quiet());
  return ReadRunConfig(run);
}

TEST(EvaluateTest, TrainedRunRollsOutThroughTheRunner) {
  TempDir tmp;
  for (const std::string algo : {"sert-dqn", "madqn", "qmix", "vdn"}) {
    SCOPED_TRACE(algo);
    RunConfig cfg = TinyRun(algo);
    cfg.train.episodes = 2;
    const std::string run = tmp.Sub(algo);
    Train(cfg, "", run, Quiet());
    const RunConfig back = ReadRunConfig(run);
    const auto world = world::World::Make(back.scenario);
    const auto learner = LoadTrainedLearner(run, back, *world);
    ASSERT_NE(learner, nullptr);
    EXPECT_EQ(learner->config().algo, algo);
    LearnedPolicy policy(learner, algo);
    EXPECT_EQ(policy.Name(), algo);
    world::Env env(world);
    CheckedPolicy a(policy);
    std::vector<world::EpisodeMetrics> first;
    for (int ep = 0; ep < 3; ++ep) {
      const auto m = planners::RunEpisode(env, a, planners::EpisodeSeed(9, ep));
      EXPECT_GT(m.steps, 0);
      EXPECT_GE(m.covered_fraction, 0);
      EXPECT_LE(m.covered_fraction, 1);
      EXPECT_GT(m.lb_steps, 0);
      first.push_back(m);
    }
    // The greedy policy is deterministic: a second learner loaded from the same run repeats
    // every move.
    const auto again = LoadTrainedLearner(run, back, *world);
    LearnedPolicy policy2(again, algo);
    CheckedPolicy b(policy2);
    for (int ep = 0; ep < 3; ++ep) {
      const auto m = planners::RunEpisode(env, b, planners::EpisodeSeed(9, ep));
      EXPECT_EQ(m.steps, first[static_cast<size_t>(ep)].steps);
      EXPECT_EQ(m.joint_return, first[static_cast<size_t>(ep)].joint_return);
    }
    EXPECT_EQ(a.moves, b.moves);
    // LearnedPolicy is the learner's ε = 0 action.
    env.Reset(123);
    Rng rng(1);
    for (int i = 0; i < env.num_uavs(); ++i) {
      EXPECT_EQ(policy.Act(env, i), learner->Act(env, i, 0.0, rng));
    }
  }
}

TEST(EvaluateTest, ARunWithoutAModelIsAnInputErrorNamingTheFile) {
  TempDir tmp;
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.train.episodes = 3;
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet(1));  // stopped: no model yet
  const RunConfig back = ReadRunConfig(run);
  const auto world = world::World::Make(back.scenario);
  try {
    LoadTrainedLearner(run, back, *world);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model.safetensors"), std::string::npos) << e.what();
  }
}

TEST(EvaluateTest, AnIndexFreeWindowModelFliesAGridAndFleetItNeverSaw) {
  // Trained on 4 x 4 with 2 UAVs; flown on 70 x 70 with 20: the learner is built for acting
  // (no mixer: it would read the whole grid) and every UAV moves legally.
  TempDir tmp;
  std::string run;
  const RunConfig back = TrainSharedWindowRun(
      tmp, [](agents::LearnerConfig& l) { l.uav_id_input = false; }, run);
  world::ScenarioConfig large = back.scenario;
  large.area.width_m = large.area.height_m = 70 * large.area.cell_m;
  large.fleet.uavs = 20;
  const auto world = world::World::Make(large);
  const auto learner = LoadTrainedLearner(run, back, *world);
  EXPECT_FALSE(learner->MixerTrained());
  LearnedPolicy policy(learner, "sert-dqn");
  world::Env env(world);
  env.Reset(3);
  for (int step = 0; step < 5 && !env.done(); ++step) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (!env.alive(i)) continue;
      const world::Move m = policy.Act(env, i);
      EXPECT_NE(env.LegalMask(i) >> static_cast<int>(m) & 1, 0) << "UAV " << i;
      env.Choose(i, m);
    }
    env.Step();
  }
}

TEST(EvaluateTest, ASummaryStateModelFliesSertDqnPlusOnAGridItNeverSaw) {
  // learner.mixer_state = "summary": the mixer's input does not depend on the grid, so a run
  // trained on the tiny grid keeps its intermediate network on 12 x 12 and SERT-DQN+ flies
  // there under comm loss (with the grid's state it is refused, the next test's first case).
  TempDir tmp;
  std::string run;
  const RunConfig back = TrainSharedWindowRun(
      tmp,
      [](agents::LearnerConfig& l) {
        l.mixer_state = "summary";
        l.state_blocks = 4;
      },
      run);
  EXPECT_EQ(back.learner.mixer_state, "summary");
  world::ScenarioConfig large = back.scenario;
  large.area.width_m = large.area.height_m = 12 * large.area.cell_m;
  large.fleet.endurance_s = 100000;
  large.faults.random_comm_loss_rate = 0.2;
  const auto world = world::World::Make(large);
  const auto policy = MakeEvalPolicy(run, run, back, large, "", *world, /*plus=*/true,
                                     /*loop_guard=*/true, "sert-dqn+");
  world::Env env(world);
  CheckedPolicy checked(*policy);
  const auto result = planners::RunEpisode(env, checked, 5);
  EXPECT_TRUE(result.success);  // the loop guard sees to it
  int disconnected = 0;
  for (const int d : result.steps_disconnected) disconnected += d;
  EXPECT_GT(disconnected, 0);  // SERT-DQN+ valued lost UAVs with the mixer
}

TEST(EvaluateTest, APerUavMixerFliesSertDqnPlusWithAnotherFleet) {
  // learner.mixer_per_uav: one hypernetwork weighs each UAV from its own slot, so the run's
  // intermediate network also fits 4 UAVs on 12 x 12, and SERT-DQN+ flies them under comm loss.
  // The fleet's mixer of the summary state is refused there, naming the key that would fit.
  for (const bool per_uav : {true, false}) {
    TempDir tmp;
    std::string run;
    const RunConfig back = TrainSharedWindowRun(
        tmp,
        [&](agents::LearnerConfig& l) {
          l.uav_id_input = false;
          l.mixer_state = "summary";
          l.state_blocks = 4;
          l.mixer_per_uav = per_uav;
        },
        run);
    EXPECT_EQ(back.learner.mixer_per_uav, per_uav);
    world::ScenarioConfig large = back.scenario;
    ASSERT_NE(large.fleet.uavs, 4);
    large.fleet.uavs = 4;
    large.area.width_m = large.area.height_m = 12 * large.area.cell_m;
    large.fleet.endurance_s = 100000;
    large.faults.random_comm_loss_rate = 0.2;
    const auto world = world::World::Make(large);
    if (!per_uav) {
      try {
        MakeEvalPolicy(run, run, back, large, "", *world, /*plus=*/true, /*loop_guard=*/true,
                       "sert-dqn+");
        ADD_FAILURE() << "no error";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("learner.mixer_per_uav = true"), std::string::npos)
            << e.what();
      }
      continue;
    }
    const auto policy = MakeEvalPolicy(run, run, back, large, "", *world, /*plus=*/true,
                                       /*loop_guard=*/true, "sert-dqn+");
    world::Env env(world);
    CheckedPolicy checked(*policy);
    const auto result = planners::RunEpisode(env, checked, 5);
    EXPECT_TRUE(result.success);
    int disconnected = 0;
    for (const int d : result.steps_disconnected) disconnected += d;
    EXPECT_GT(disconnected, 0);
  }
}

TEST(EvaluateTest, AnotherGridOrFleetIsAnInputErrorNamingTheModel) {
  TempDir tmp;
  RunConfig cfg = TinyRun("sert-dqn");
  cfg.train.episodes = 1;
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet());
  const RunConfig back = ReadRunConfig(run);
  const std::string model = (fs::path(run) / "model.safetensors").string();
  for (int variant = 0; variant < 2; ++variant) {
    world::ScenarioConfig sc = back.scenario;
    if (variant == 0) {
      sc.area.width_m = 1000;  // 5 columns
    } else {
      sc.fleet.uavs = 3;
    }
    const auto world = world::World::Make(sc);
    try {
      LoadTrainedLearner(run, back, *world);
      ADD_FAILURE() << "no InputError for variant " << variant;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(model), std::string::npos) << e.what();
    }
  }
  // The same grid and fleet with faults is fine: the networks' shapes match.
  world::ScenarioConfig faulty = back.scenario;
  faulty.faults.random_comm_loss_rate = 0.2;
  const auto world = world::World::Make(faulty);
  const auto learner = LoadTrainedLearner(run, back, *world);
  LearnedPolicy policy(learner, "sert-dqn");
  world::Env env(world);
  CheckedPolicy checked(policy);
  EXPECT_GT(planners::RunEpisode(env, checked, 5).steps, 0);
}

TEST(ResolveEvalAlgo, TheRunsOwnAlgorithmOrSertDqnPlusAndAnErrorNamingTheOption) {
  EXPECT_EQ(ResolveEvalAlgo("", "qmix", "--algo").name, "qmix");
  EXPECT_FALSE(ResolveEvalAlgo("", "qmix", "--algo").plus);
  EXPECT_EQ(ResolveEvalAlgo("sert-dqn", "sert-dqn", "--algo").name, "sert-dqn");
  const EvalAlgo plus = ResolveEvalAlgo("sert-dqn+", "sert-dqn", "algo");
  EXPECT_EQ(plus.name, "sert-dqn+");
  EXPECT_TRUE(plus.plus);
  for (const char* option : {"--algo", "algo"}) {
    try {
      ResolveEvalAlgo("madqn", "sert-dqn", option);
      ADD_FAILURE() << "no error for " << option;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string(option) +
                    " madqn does not match the run's learner.algo = \"sert-dqn\" (a run "
                    "evaluates its own algorithm, or sert-dqn+ for a sert-dqn run)");
    }
  }
}

}  // namespace
}  // namespace sert::train
