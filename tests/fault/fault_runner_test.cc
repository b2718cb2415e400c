// Missions under faults through the fault runner: the return rule (max_loss_s) flies the
// shortest known path home and leaves, the others carry on; a fleet reduced by failures to
// one UAV still covers everything, with the greedy planner and with a trained policy that
// the survivor takes from the policy bank.
#include "sert/fault/fault_runner.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "fault_test_util.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/return_path.h"
#include "sert/planners/planner.h"
#include "sert/train/evaluate.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT
using world::Pos;

// Records UAV `uav`'s position after every step.
class PathTrace : public planners::TraceSink {
 public:
  explicit PathTrace(int uav) : uav_(uav) {}
  void OnStep(const world::Env& env) override { path.push_back(env.pos(uav_)); }
  std::vector<Pos> path;

 private:
  int uav_;
};

TEST(ReturnRule, FliesTheShortestKnownPathHomeAndLeaves) {
  // One UAV, never heard; lost longer than 20 s (two 10 s steps) it turns home after step 3.
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}});
  cfg.faults.comm_loss.push_back({.uav = 0, .start_step = 0, .end_step = 1000});
  cfg.faults.max_loss_s = 20;
  auto w = world::World::Make(cfg);
  auto planner = planners::MakePlanner("greedy", *w);
  world::Env env(w);
  for (int k = 0; k < 4; ++k) {
    PathTrace trace(0);
    const FaultEpisode e =
        RunFaultEpisode(env, *planner, nullptr, planners::EpisodeSeed(3, k), &trace);
    ASSERT_GE(trace.path.size(), 3u);
    const Pos turn = trace.path[2];  // where it was when the rule fired
    const Pos ugv = env.ugv_cell();
    const int home = std::abs(turn.row - ugv.row) + std::abs(turn.col - ugv.col);
    EXPECT_EQ(e.metrics.steps, 3 + home);
    EXPECT_EQ(trace.path.back(), ugv);
    for (size_t s = 3; s < trace.path.size(); ++s) {  // every step one closer
      const int d = std::abs(trace.path[s].row - ugv.row) + std::abs(trace.path[s].col - ugv.col);
      EXPECT_EQ(d, home - static_cast<int>(s - 2));
    }
    EXPECT_EQ(e.faults.uavs_returned, 1);
    EXPECT_TRUE(env.retired(0));
    EXPECT_EQ(e.metrics.uavs_failed, 0);
  }
}

TEST(ReturnRule, TheOthersCarryOnToFullCoverage) {
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}, {4, 4}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 1, .end_step = 1000});
  cfg.faults.max_loss_s = 30;
  auto w = world::World::Make(cfg);
  auto planner = planners::MakePlanner("greedy", *w);
  world::Env env(w);
  const FaultEpisode e = RunFaultEpisode(env, *planner, nullptr, 7);
  EXPECT_TRUE(e.metrics.success);
  EXPECT_EQ(e.faults.uavs_returned, 1);
  EXPECT_TRUE(env.retired(1));
  EXPECT_DOUBLE_EQ(e.metrics.covered_fraction, 1.0);
  EXPECT_EQ(e.faults.first_fault_step, 1);
  EXPECT_GT(e.faults.coverage_after_faults, 0.0);
}

TEST(FaultMetrics, AllQuietWithoutFaults) {
  auto w = world::World::Make(OpenScenario(4, 4, {{0, 0}, {3, 3}}));
  auto planner = planners::MakePlanner("greedy", *w);
  world::Env env(w);
  const FaultEpisode a = RunFaultEpisode(env, *planner, nullptr, 5);
  const world::EpisodeMetrics b = planners::RunEpisode(env, *planner, 5);
  EXPECT_EQ(a.metrics.steps, b.steps);
  EXPECT_EQ(a.metrics.coverage_curve, b.coverage_curve);
  EXPECT_EQ(a.faults.first_fault_step, -1);
  EXPECT_EQ(a.faults.steps_disconnected, 0);
  EXPECT_EQ(a.faults.uavs_returned, 0);
  EXPECT_DOUBLE_EQ(a.faults.coverage_after_faults, 0.0);
  EXPECT_EQ(FaultScalars(a.faults).size(), 7u);
}

// Three UAVs; UAV 3 fails after 3 cells and UAV 2 at step 4 (as in paper Fig. 15-17).
world::ScenarioConfig TwoFailures(int rows, int cols) {
  world::ScenarioConfig cfg = OpenScenario(rows, cols, {{0, 0}, {0, cols - 1}, {rows - 1, 0}});
  cfg.faults.failure.push_back({.uav = 2, .at_step = -1, .after_cells = 3});
  cfg.faults.failure.push_back({.uav = 1, .at_step = 4, .after_cells = -1});
  return cfg;
}

TEST(OneSurvivor, GreedyStillCoversEverything) {
  auto w = world::World::Make(TwoFailures(5, 5));
  auto planner = planners::MakePlanner("greedy", *w);
  world::Env env(w);
  for (int k = 0; k < 5; ++k) {
    const FaultEpisode e = RunFaultEpisode(env, *planner, nullptr, planners::EpisodeSeed(1, k));
    EXPECT_TRUE(e.metrics.success) << "episode " << k;
    EXPECT_EQ(e.metrics.uavs_failed, 2);
    EXPECT_EQ(env.num_alive(), 1);
  }
}

TEST(OneSurvivor, TrainedPolicyFromTheBankCoversEverything) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a learning-quality check: release builds only (it trains for minutes here)";
#endif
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
  const std::string dir = (TempDir() / "one_uav").string();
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
