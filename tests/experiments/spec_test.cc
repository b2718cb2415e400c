// The paper specs and the run plan: every spec builds a valid config at both sizes, the
// algorithm names map to the right training settings, runs and shards partition exactly,
// the base config is the paper's, statistics over seeds are right, bad input names itself.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "experiments_test_util.h"
#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/experiments/algorithms.h"
#include "sert/experiments/base_config.h"
#include "sert/experiments/report.h"
#include "sert/experiments/run_one.h"
#include "sert/experiments/run_plan.h"
#include "sert/experiments/specs.h"
#include "sert/experiments/stats.h"

namespace sert::experiments {
namespace {

using ::testing::HasSubstr;

TEST(PaperSpecs, CoverEveryFigureAndTableOfTheIssue) {
  std::set<std::string> names;
  for (const auto& s : PaperSpecs()) names.insert(s.name);
  EXPECT_EQ(names, (std::set<std::string>{"fig3", "fig4", "fig5-6", "fig7", "fig8", "fig9-10",
                                          "fig11-12", "fig13", "fig14", "fig15-17", "fig18",
                                          "table2", "comm-loss", "comm-loss-large", "layouts"}));
}

TEST(PaperSpecs, EveryConditionBuildsAValidConfigAtBothSizes) {
  for (const auto& s : PaperSpecs()) {
    SCOPED_TRACE(s.name);
    EXPECT_NO_THROW(ValidateSpec(s));
    EXPECT_FALSE(s.plots.empty());
    EXPECT_FALSE(s.metrics.empty());
    for (const char* planner : {"greedy", "rollout"}) {
      EXPECT_NE(std::find(s.algorithms.begin(), s.algorithms.end(), planner), s.algorithms.end())
          << "every spec carries the " << planner << " reference";
    }
    EXPECT_LE(s.quick.train_episodes, 50);
    EXPECT_LE(s.quick.eval_episodes, 10);
    EXPECT_GE(s.quick.seeds, 2) << "a CI needs two seeds";
  }
}

TEST(PaperSpecs, FollowThePaperSettings) {
  const ExperimentSpec& fig14 = FindSpec("fig14");
  EXPECT_EQ(fig14.full.seeds, 10);  // paper §5.6: 10 runs
  EXPECT_EQ(fig14.full.train_episodes, 3000);
  const Size full = SizeOf(fig14, false, 0);
  const auto runs = PlanRuns(fig14, full);
  const train::RunConfig c = TrainConfigOf(fig14, full, runs.front());
  EXPECT_EQ(c.scenario.area.width_m, 3000);
  EXPECT_EQ(c.scenario.map.obstacles, 5);
  EXPECT_EQ(FindSpec("fig3").full.train_episodes, 2000);  // "after 2000 episodes"
  for (const char* name : {"fig4", "fig7", "fig13", "table2"}) {
    EXPECT_EQ(FindSpec(name).full.seeds, 5) << name;
  }
  // Table 2's numbers are in the spec, for the report.
  const ExperimentSpec& t2 = FindSpec("table2");
  ASSERT_EQ(t2.paper.size(), 6u);
  EXPECT_EQ(t2.paper[0].algo, "sert-dqn+");
  EXPECT_EQ(t2.paper[0].value, 131);
  EXPECT_EQ(t2.paper[5].value, 18);
  // Its faults apply at evaluation only: training is fault-free; the first condition is the
  // same trainings without the faults.
  const Size ts = SizeOf(t2, true, 0);
  ASSERT_EQ(t2.conditions.size(), 2u);
  EXPECT_EQ(t2.conditions[0].key, "nofault");
  EXPECT_TRUE(t2.conditions[0].eval_overrides.empty());
  RunKey k{1, "sert-dqn", 0, "x"};
  EXPECT_TRUE(TrainConfigOf(t2, ts, k).scenario.faults.comm_loss.empty());
  EXPECT_EQ(config::ToToml(TrainConfigOf(t2, ts, k)),
            config::ToToml(TrainConfigOf(t2, ts, RunKey{0, "sert-dqn", 0, "x"})));
  const auto losses = EvalConfigOf(t2, ts, k).scenario.faults.comm_loss;
  ASSERT_EQ(losses.size(), 3u);
  for (const auto& w : losses) EXPECT_EQ(w.uav, 1);  // UAV 2
  // The comm-loss studies: random losses of every UAV at evaluation, 15 x 15 trains 300
  // episodes.
  const ExperimentSpec& cl = FindSpec("comm-loss-large");
  EXPECT_EQ(cl.full.train_episodes, 300);
  const Size cs = SizeOf(cl, false, 0);
  const RunKey r = PlanRuns(cl, cs).front();
  EXPECT_EQ(TrainConfigOf(cl, cs, r).scenario.faults.random_comm_loss_rate, 0.0);
  EXPECT_EQ(EvalConfigOf(cl, cs, r).scenario.faults.random_comm_loss_rate, 0.05);
  EXPECT_EQ(TrainConfigOf(cl, cs, r).scenario.fleet.uavs, 5);
}

TEST(PaperSpecs, LambdaSweepSetsLambda) {
  const ExperimentSpec& fig4 = FindSpec("fig4");
  const Size size = SizeOf(fig4, false, 0);
  std::set<double> lambdas;
  for (const RunKey& k : PlanRuns(fig4, size)) {
    if (k.algo == "sert-dqn") lambdas.insert(TrainConfigOf(fig4, size, k).learner.lambda);
  }
  EXPECT_EQ(lambdas.size(), 9u);
  EXPECT_DOUBLE_EQ(*lambdas.begin(), 0.1);
  EXPECT_DOUBLE_EQ(*lambdas.rbegin(), 0.9);
}

TEST(BaseRunConfig, IsThePapersScenarioWithTheDefaultLearnerAndOneThreadPerRun) {
  const train::RunConfig c = BaseRunConfig();
  EXPECT_EQ(c.scenario.area.width_m, 1000);
  EXPECT_EQ(c.scenario.area.cell_m, 200);
  EXPECT_EQ(c.scenario.fleet.speed_mps, 20);
  EXPECT_EQ(c.scenario.fleet.endurance_s, 1800);
  EXPECT_EQ(c.scenario.rewards.preset, "paper");
  EXPECT_EQ(c.learner.hidden, (std::vector<int>{128, 64}));
  EXPECT_EQ(c.learner.observation, "window");  // the default learner preset, dqfd-rollout
  EXPECT_EQ(c.learner.demonstrations, "rollout");
  EXPECT_TRUE(c.learner.shared_network);
  EXPECT_EQ(c.learner.n_step, 5);
  EXPECT_TRUE(c.learner.safe_moves);
  EXPECT_TRUE(c.learner.double_q);
  EXPECT_DOUBLE_EQ(c.learner.lambda, 0.6);  // the paper's, for the studies to vary
  EXPECT_EQ(c.train.threads, 1);
  // Another preset replaces the learner and nothing else; `paper` is Table 1 exactly.
  const train::RunConfig tuned = BaseRunConfig("tuned");
  EXPECT_EQ(tuned.learner.observation, "egocentric");
  EXPECT_FALSE(tuned.learner.shared_network);
  const train::RunConfig paper = BaseRunConfig("paper");
  EXPECT_EQ(paper.learner.observation, train::RunConfig{}.learner.observation);
  EXPECT_FALSE(paper.learner.double_q);
  EXPECT_EQ(paper.scenario.area.cell_m, 200);
  EXPECT_THROW(BaseRunConfig("fast"), InputError);
}

TEST(SizeOf, CarriesTheLearnerPresetIntoEveryRunsConfig) {
  const ExperimentSpec& t2 = FindSpec("table2");
  const Size def = SizeOf(t2, true, 0);
  EXPECT_EQ(def.learner_preset, "dqfd-rollout");
  // The quick size cuts the teacher's demonstrations and pre-training; the full one keeps them.
  const RunKey k0 = PlanRuns(t2, def).front();
  EXPECT_EQ(TrainConfigOf(t2, def, k0).learner.demo_episodes, 4);
  EXPECT_EQ(TrainConfigOf(t2, def, k0).learner.pretrain_steps, 20);
  const Size full = SizeOf(t2, false, 0);
  EXPECT_EQ(TrainConfigOf(t2, full, k0).learner.demo_episodes, 3000);
  EXPECT_EQ(TrainConfigOf(t2, full, k0).learner.pretrain_steps, 20000);
  const Size paper = SizeOf(t2, true, 0, 0, "paper");
  const RunKey k = PlanRuns(t2, paper).front();
  EXPECT_EQ(TrainConfigOf(t2, paper, k).learner.observation,
            train::RunConfig{}.learner.observation);
  EXPECT_EQ(TrainConfigOf(t2, def, k).learner.observation, "window");
}

TEST(ResolveRunConfig, AppliesOverridesInOrderAndNamesBadKeys) {
  const auto c = ResolveRunConfig({"fleet.uavs=4", "fleet.uavs=3", "learner.lambda=0.2"}, "t");
  EXPECT_EQ(c.scenario.fleet.uavs, 3);
  EXPECT_DOUBLE_EQ(c.learner.lambda, 0.2);
  try {
    ResolveRunConfig({"fleet.wings=2"}, "spec x");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("wings"));
  }
  EXPECT_THROW(ResolveRunConfig({"fleet.uavs=99"}, "spec x"), InputError);
}

TEST(Algorithms, MapToTrainingAndEvaluationModes) {
  EXPECT_EQ(ModeOf("sert-dqn").sampler, "similarity");
  EXPECT_EQ(ModeOf("sert-dqn-shared").sampler, "shared_uniform");
  EXPECT_EQ(ModeOf("sert-dqn-independent").sampler, "independent");
  EXPECT_EQ(ModeOf("sert-dqn-independent").learner_algo, "sert-dqn");
  EXPECT_EQ(ModeOf("madqn").learner_algo, "madqn");
  EXPECT_EQ(ModeOf("qmix").learner_algo, "qmix");
  EXPECT_EQ(ModeOf("greedy").kind, EvalKind::kPlanner);
  EXPECT_TRUE(TrainOverrides(ModeOf("greedy")).empty());
  EXPECT_EQ(ModeOf("sert-dqn+").kind, EvalKind::kFaultTolerant);
  EXPECT_EQ(ModeOf("sert-dqn+").learner_algo, "sert-dqn");
  EXPECT_FALSE(ModeOf("sert-dqn+").loop_guard);
  // The loop-guarded variants train as their algorithm (the same trainings) and evaluate apart.
  EXPECT_EQ(ModeOf("sert-dqn+guard").kind, EvalKind::kFaultTolerant);
  EXPECT_TRUE(ModeOf("sert-dqn+guard").loop_guard);
  EXPECT_EQ(ModeOf("sert-dqn-guard").kind, EvalKind::kLearned);
  EXPECT_TRUE(ModeOf("sert-dqn-guard").loop_guard);
  EXPECT_EQ(TrainOverrides(ModeOf("sert-dqn-guard")), TrainOverrides(ModeOf("sert-dqn")));
  EXPECT_EQ(TrainOverrides(ModeOf("sert-dqn+guard")), TrainOverrides(ModeOf("sert-dqn+")));
  try {
    ModeOf("dqn-9000");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dqn-9000"));
    EXPECT_THAT(e.what(), HasSubstr("madqn"));
  }
  EXPECT_THROW(FindSpec("fig99"), InputError);
}

TEST(RunPlan, OrdersRunsAndPartitionsShardsExactly) {
  const ExperimentSpec spec = testing::TinySpec();
  const Size size = SizeOf(spec, false, 3);
  const auto runs = PlanRuns(spec, size);
  ASSERT_EQ(runs.size(), 2u * 3u * 3u);  // conditions × algorithms × seeds
  EXPECT_EQ(runs[0].id, "obstacles0__sert-dqn__s0");
  EXPECT_EQ(runs[1].id, "obstacles0__sert-dqn__s1");
  EXPECT_EQ(runs.back().id, "obstacles2__greedy__s2");
  std::multiset<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    for (const auto& k : SelectShard(runs, Shard{i, 4})) seen.insert(k.id);
  }
  ASSERT_EQ(seen.size(), runs.size());
  for (const auto& k : runs) EXPECT_EQ(seen.count(k.id), 1u) << k.id;
  // Every run of a seed trains with that seed and evaluates on the same episodes.
  const auto a = TrainConfigOf(spec, size, runs[1]);
  EXPECT_EQ(a.train.seed, 1);
  EXPECT_EQ(a.train.episodes, 5);
  EXPECT_EQ(a.learner.algo, "sert-dqn");
  EXPECT_EQ(TrainConfigOf(spec, size, runs[4]).learner.algo, "madqn");
}

TEST(RunPlan, QuickSizeKeepsItsConditions) {
  const ExperimentSpec& fig7 = FindSpec("fig7");
  std::set<int> fleets;
  const Size q = SizeOf(fig7, true, 0);
  for (const auto& k : PlanRuns(fig7, q)) {
    fleets.insert(TrainConfigOf(fig7, q, k).scenario.fleet.uavs);
  }
  EXPECT_EQ(fleets, (std::set<int>{1, 3}));
}

TEST(ParseShard, AcceptsIOverNAndRejectsTheRest) {
  const Shard s = ParseShard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  for (const char* bad : {"5/5", "-1/3", "1", "a/b", "1/0", "1/2/3", ""}) {
    try {
      ParseShard(bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("--shard")) << bad;
    }
  }
}

TEST(Stats, MeanStdAndStudentInterval) {
  const SeedStats s = StatsOf({1, 2, 3, 4, 5});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.std, 1.5811388, 1e-6);
  EXPECT_NEAR(s.ci95, 2.776 * 1.5811388 / std::sqrt(5.0), 1e-6);
  const SeedStats one = StatsOf({7});
  EXPECT_EQ(one.mean, 7);
  EXPECT_EQ(one.ci95, 0);
  EXPECT_EQ(StatsOf({}).n, 0);
  EXPECT_DOUBLE_EQ(StudentT975(1), 12.706);
  EXPECT_DOUBLE_EQ(StudentT975(100), 1.96);
}

TEST(EpisodeColumns, CoverageAt100sReadsTheCurveAtTenSteps) {
  world::EpisodeMetrics m;
  for (int k = 0; k <= 12; ++k) m.coverage_curve.push_back(static_cast<float>(k) / 20.0f);
  auto value = [&](double dt) {
    for (const auto& [name, v] : EpisodeColumns(m, dt)) {
      if (name == kCoverageAt100s) return v;
    }
    return -1.0;
  };
  EXPECT_NEAR(value(10), 0.5, 1e-6);  // 100 s = 10 steps of 10 s
  EXPECT_NEAR(value(5), 0.6, 1e-6);   // 20 steps: the episode ended at 12, keeps its last
}

TEST(Report, MetricDirections) {
  EXPECT_TRUE(HigherIsBetter("joint_return"));
  EXPECT_TRUE(HigherIsBetter(kCoverageAt100s));
  EXPECT_FALSE(HigherIsBetter("coverage_time_s"));
  EXPECT_FALSE(HigherIsBetter("overlap_cells"));
}

}  // namespace
}  // namespace sert::experiments
