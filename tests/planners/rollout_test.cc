// Rollouts: seeds, determinism, the lower bound in the metrics, traces that replay as plans,
// the random planner and the summary statistics.
#include "sert/planners/rollout.h"

#include <gtest/gtest.h>

#include <sstream>

#include "sert/planners/greedy.h"
#include "sert/planners/lower_bound.h"
#include "sert/planners/plan_replay.h"
#include "sert/planners/random_policy.h"
#include "sert/world/env.h"
#include "test_util.h"

namespace sert::planners {
namespace {

using test::PresetConfig;
using world::Env;
using world::World;

TEST(Rollout, SeedsAreDistinctStreams) {
  EXPECT_NE(EpisodeSeed(1, 0), EpisodeSeed(1, 1));
  EXPECT_NE(EpisodeSeed(1, 0), EpisodeSeed(2, 0));
  EXPECT_NE(PolicySeed(EpisodeSeed(1, 0)), EpisodeSeed(1, 0));
  EXPECT_EQ(EpisodeSeed(5, 3), EpisodeSeed(5, 3));
}

TEST(Rollout, MetricsCarryTheLowerBoundOfTheEpisode) {
  Env env(World::Make(PresetConfig("paper-large")));
  GreedyPolicy greedy;
  for (int k = 0; k < 10; ++k) {
    const EpisodeMetrics m = RunEpisode(env, greedy, EpisodeSeed(3, k));
    const CoverageBound b = CoverageLowerBound(env.truth(), env.starts());
    EXPECT_EQ(b.free_reachable, m.cells_to_cover);
    EXPECT_EQ(m.lb_steps, b.steps);
    EXPECT_DOUBLE_EQ(m.lb_s, b.steps * 10.0);
    EXPECT_DOUBLE_EQ(m.lb_gap, m.coverage_time_s / m.lb_s - 1.0);
    EXPECT_EQ(env.metrics().lb_steps, m.lb_steps);
  }
}

TEST(Rollout, RandomPolicyIsDeterministicPerSeed) {
  Env env(World::Make(PresetConfig("paper-small")));
  RandomPolicy random;
  const auto a = RunEpisodes(env, random, 8, 5);
  const auto b = RunEpisodes(env, random, 8, 5);
  const auto c = RunEpisodes(env, random, 9, 5);
  ASSERT_EQ(a.size(), 5u);
  bool differs = false;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(world::ScalarMetrics(a[k]), world::ScalarMetrics(b[k]));
    EXPECT_EQ(a[k].coverage_curve, b[k].coverage_curve);
    differs = differs || world::ScalarMetrics(a[k]) != world::ScalarMetrics(c[k]);
  }
  EXPECT_TRUE(differs);
}

// Turns a trace into a plan: the step, uav and action columns.
std::string TraceToPlan(const std::string& trace, int episode) {
  std::istringstream in(trace);
  std::string line;
  std::getline(in, line);  // header
  std::string plan = "step,uav,action\n";
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (std::stoi(f[0]) != episode) continue;
    plan += f[1] + "," + f[2] + "," + f[5] + "\n";
  }
  return plan;
}

TEST(Rollout, TraceReplaysAsAPlan) {
  world::ScenarioConfig cfg = PresetConfig("paper-large");
  cfg.faults.comm_loss.push_back({.uav = 2, .start_step = 3, .end_step = 12});
  cfg.faults.failure.push_back({.uav = 4, .at_step = 10, .after_cells = -1});
  Env env(World::Make(cfg));
  GreedyPolicy greedy;
  CsvTrace trace;
  const auto runs = RunEpisodes(env, greedy, 4, 3, &trace);
  for (int k = 0; k < 3; ++k) {
    PlanPolicy plan = PlanPolicy::Parse(TraceToPlan(trace.text(), k), "trace", env.num_uavs());
    const EpisodeMetrics replay = RunEpisode(env, plan, EpisodeSeed(4, k));
    EXPECT_EQ(world::ScalarMetrics(replay), world::ScalarMetrics(runs[static_cast<size_t>(k)]));
    EXPECT_EQ(replay.uavs_failed, 1);
  }
}

TEST(Rollout, SummaryMeansAndStandardDeviations) {
  EpisodeMetrics a;
  a.success = true;
  a.coverage_time_s = 100;
  a.lb_gap = 0.25;
  EpisodeMetrics b;
  b.success = false;
  b.coverage_time_s = 200;
  b.lb_gap = 0.75;
  const auto s = Summarize({a, b});
  EXPECT_EQ(s["episodes"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(s["success_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["mean_lb_gap"].get<double>(), 0.5);
  const auto& t = s["metrics"]["coverage_time_s"];
  EXPECT_DOUBLE_EQ(t["mean"].get<double>(), 150.0);
  EXPECT_NEAR(t["std"].get<double>(), 70.710678118654755, 1e-9);  // sample std of {100, 200}
  EXPECT_DOUBLE_EQ(t["min"].get<double>(), 100.0);
  EXPECT_DOUBLE_EQ(t["max"].get<double>(), 200.0);
  EXPECT_DOUBLE_EQ(Summarize({a})["metrics"]["coverage_time_s"]["std"].get<double>(), 0.0);
  // Every scalar metric is summarised.
  for (const auto& [name, v] : world::ScalarMetrics(a)) {
    EXPECT_TRUE(s["metrics"].contains(name)) << name;
  }
}

}  // namespace
}  // namespace sert::planners
