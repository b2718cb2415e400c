// A fleet reduced by failures to one UAV still covers everything with a trained policy that
// the survivor takes from the policy bank (issue 4; paper §5.7.1). A learning-quality check,
// so it lives under the `convergence` label (release build only), beside the unit tests of
// the fault runner in tests/fault/fault_runner_test.cc.
#include <gtest/gtest.h>

#include "../fault/fault_test_util.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/policy_bank.h"
#include "sert/planners/rollout.h"
#include "sert/train/evaluate.h"
#include "sert/train/trainer.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT

TEST(OneSurvivor, TrainedPolicyFromTheBankCoversEverything) {
  // A one-UAV SERT-DQN trained here on a 3 x 3 grid is the bank's member for one UAV; the
  // three-UAV networks are untrained. UAV 3 fails at step 1 and UAV 2 at step 2, and UAV 0 finishes
  // the mission on the trained network.
  train::RunConfig cfg;
  cfg.scenario = OpenScenario(3, 3, {{0, 0}});
  cfg.scenario.fleet.starts.clear();  // random starts: it learns from everywhere
  cfg.scenario.rewards = world::RewardPreset("shaped");
  cfg.learner.hidden = {64, 32};
  cfg.learner.mixer_hidden = 32;
  cfg.learner.epsilon_steps = 3000;
  cfg.train.episodes = 400;
  cfg.train.threads = 1;
  const std::string dir = (ProcessTempDir() / "one_uav").string();
  train::TrainOptions options;
  options.progress = false;
  train::Train(cfg, "", dir, options);

  world::ScenarioConfig eval = OpenScenario(3, 3, {{0, 0}, {0, 2}, {2, 0}});
  eval.fleet.starts.clear();
  eval.rewards = world::RewardPreset("shaped");
  eval.faults.failure.push_back({.uav = 2, .at_step = 1, .after_cells = -1});
  eval.faults.failure.push_back({.uav = 1, .at_step = 2, .after_cells = -1});
  auto w3 = world::World::Make(eval);
  PolicyBank bank;
  {
    world::ScenarioConfig one = eval;
    one.fleet.uavs = 1;
    one.faults = {};
    auto w1 = world::World::Make(one);
    bank.Add(1, train::LoadTrainedLearner(dir, train::ReadRunConfig(dir), *w1));
  }
  std::shared_ptr<agents::Learner> own = agents::MakeLearner(cfg.learner, cfg.replay, *w3, 5, 1);
  FaultTolerantPolicy policy(own, bank, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w3);
  int checked = 0;
  int successes = 0;
  for (int k = 0; k < 10; ++k) {
    const FaultEpisode e = RunFaultEpisode(env, policy, &policy, planners::EpisodeSeed(2, k));
    if (e.metrics.success && e.metrics.uavs_failed < 2) continue;  // done before the failures
    ++checked;
    EXPECT_EQ(e.metrics.uavs_failed, 2) << "episode " << k;
    EXPECT_TRUE(policy.assignment().from_bank) << "episode " << k;
    successes += e.metrics.success ? 1 : 0;
  }
  // A greedy learned policy can loop; the trained one covers (nearly) every mission.
  EXPECT_GE(checked, 5);
  EXPECT_GE(successes * 10, checked * 8) << successes << " of " << checked;
}

}  // namespace
}  // namespace sert::fault
