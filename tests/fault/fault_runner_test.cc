// Missions under faults through the fault runner: the return rule (max_loss_s) flies the
// shortest known path home and leaves, the others carry on; a fleet reduced by failures to
// one UAV still covers everything with the greedy planner (with a trained policy from the
// policy bank: tests/convergence/survivor_test.cc, a learning-quality check).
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
    // Returned, not failed: the episode ends with no UAV left, reported apart.
    EXPECT_FALSE(e.metrics.all_failed);
    EXPECT_TRUE(e.metrics.all_left);
    EXPECT_EQ(e.metrics.uavs_retired, 1);
  }
}

// Records, after every step, what the UGV predicts for UAV `uav`.
class PredictionTrace : public planners::TraceSink {
 public:
  explicit PredictionTrace(int uav) : uav_(uav) {}
  struct Row {
    int step;
    bool alive;
    bool heard;
    bool predicted_pos;
    int predicted_cells;
    bool broadcast_is_truth;  // the broadcast CDM is the UGV's own (no prediction in it)
  };
  void OnStep(const world::Env& env) override {
    int cells = 0;
    bool same = true;
    for (int c = 0; c < env.rows() * env.cols(); ++c) {
      cells += env.Predicted(uav_, c) ? 1 : 0;
      same &= env.ugv_broadcast_cdm()[c] == env.ugv_cdm()[c];
    }
    rows.push_back({env.step(), env.alive(uav_), env.UgvHears(uav_), env.PredictedPos(uav_).Valid(),
                    cells, same});
  }
  std::vector<Row> rows;

 private:
  int uav_;
};

TEST(ReturnRule, TheUgvDropsTheReturningUavsPrediction) {
  // UAV 1 is lost from step 1 on; lost longer than 30 s it turns home after step 4. Until
  // then the UGV shadows it; from the turn on it predicts nothing for it and broadcasts no
  // predicted cell of it (DESIGN.md §5).
  world::ScenarioConfig cfg = OpenScenario(7, 7, {{0, 0}, {6, 6}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 1, .end_step = 1000});
  cfg.faults.max_loss_s = 30;
  auto w = world::World::Make(cfg);
  auto learner = FixedLearner(*w, 21);
  FaultTolerantPolicy policy(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w);
  int flown_home = 0;
  for (int k = 0; k < 6; ++k) {
    PredictionTrace trace(1);
    RunFaultEpisode(env, policy, &policy, planners::EpisodeSeed(4, k), &trace);
    for (const auto& r : trace.rows) {
      if (!r.alive || r.heard) continue;
      if (r.step == 1) continue;  // lost since this step: the first prediction comes next
      if (r.step <= 4) {
        EXPECT_TRUE(r.predicted_pos) << "episode " << k << " step " << r.step;
        EXPECT_GT(r.predicted_cells, 0) << "episode " << k << " step " << r.step;
      } else {
        ++flown_home;
        EXPECT_FALSE(r.predicted_pos) << "episode " << k << " step " << r.step;
        EXPECT_EQ(r.predicted_cells, 0) << "episode " << k << " step " << r.step;
        EXPECT_TRUE(r.broadcast_is_truth) << "episode " << k << " step " << r.step;
      }
    }
  }
  EXPECT_GT(flown_home, 0);  // some episode had a way home to check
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
  // Eight fleet-wide columns (the loop guard's moves last), then the networks per UAV (none
  // for a planner).
  EXPECT_EQ(FaultScalars(a.faults).size(), 8u + 2u * 2u);
  EXPECT_EQ(a.faults.loop_guard_overrides, 0);
  EXPECT_EQ(a.faults.networks, (std::vector<int>{0, 0}));
  EXPECT_EQ(a.faults.network_slot, (std::vector<int>{-1, -1}));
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

}  // namespace
}  // namespace sert::fault
