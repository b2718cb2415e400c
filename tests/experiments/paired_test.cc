// Paired statistics of the fault experiments (experiments/paired.h) on hand-made run
// results: differences episode by episode, wins / ties / losses, the interval, the pairing
// by seed and episode seed, and the report section.
#include "sert/experiments/paired.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "experiments_test_util.h"

namespace sert::experiments {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

TEST(Paired, DifferencesWinsTiesAndTheInterval) {
  // Differences {0, 1, -1}: mean 0, sd 1, t_{0.975, 2} = 4.303.
  const PairedStats p = PairedOf({1, 2, 3}, {1, 1, 4}, false);
  EXPECT_EQ(p.n, 3);
  EXPECT_DOUBLE_EQ(p.mean, 0.0);
  EXPECT_DOUBLE_EQ(p.std, 1.0);
  EXPECT_NEAR(p.ci95, 4.303 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(p.wins, 1);  // lower is better: 3 against 4
  EXPECT_EQ(p.ties, 1);
  EXPECT_EQ(p.losses, 1);
  const PairedStats h = PairedOf({1, 0}, {0, 0}, true);
  EXPECT_EQ(h.wins, 1);
  EXPECT_EQ(h.ties, 1);
}

json Episode(int k, double time, double overlap, bool success) {
  return {{"episode", k},
          {"episode_seed", 100 + k},
          {"coverage_time_s", time},
          {"mission_time_s", time + 10},
          {"overlap_cells", overlap},
          {"success", success ? 1.0 : 0.0}};
}

// A finished run of seed 0 at condition "c" with `episodes`.
json DoneRun(const std::string& algo, std::vector<json> episodes) {
  json r = {{"condition", "c"}, {"algo", algo}, {"seed", 0}, {"status", "done"}};
  r["episodes"] = std::move(episodes);
  return r;
}

json RunResult(const std::string& algo, int seed, std::vector<json> faults,
               std::vector<json> none) {
  json r = {{"condition", "c"}, {"algo", algo}, {"seed", seed}, {"status", "done"}};
  r["episodes"] = faults;
  r["episodes_nofault"] = none;
  return r;
}

TEST(Paired, SummaryPairsRunsBySeedAndEpisodes) {
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].key = "c";
  spec.conditions[0].label = "lossy";
  spec.algorithms = {"sert-dqn+", "sert-dqn"};
  const std::vector<json> none = {Episode(0, 100, 1, true), Episode(1, 120, 2, true)};
  std::vector<json> results = {
      RunResult("sert-dqn+", 0, {Episode(0, 110, 2, true), Episode(1, 130, 2, true)}, none),
      RunResult("sert-dqn", 0, {Episode(0, 120, 3, true), Episode(1, 130, 4, true)}, none),
      RunResult("sert-dqn+", 1, {Episode(0, 100, 1, true), Episode(1, 1800, 9, false)}, none),
      RunResult("sert-dqn", 1, {Episode(0, 140, 1, true), Episode(1, 1800, 9, false)}, none),
  };
  const json p = PairedSummary(spec, results);
  ASSERT_EQ(p["plus_vs_stale"].size(), 1u);
  const json& c = p["plus_vs_stale"][0];
  EXPECT_EQ(c["seeds"], 2);
  EXPECT_DOUBLE_EQ(c["same_without_faults"].get<double>(), 1.0);
  // Coverage time differences: seed 0 {-10, 0}, seed 1 {-40, 0}.
  const json& t = c["metrics"]["coverage_time_s"];
  EXPECT_EQ(t["n"], 4);
  EXPECT_DOUBLE_EQ(t["mean"].get<double>(), -12.5);
  EXPECT_EQ(t["wins"], 2);
  EXPECT_EQ(t["ties"], 2);
  EXPECT_EQ(t["losses"], 0);
  EXPECT_EQ(t["seeds"]["n"], 2);
  EXPECT_DOUBLE_EQ(t["seeds"]["mean"].get<double>(), -12.5);  // means -5 and -20
  // Only the three pairs where both finished.
  const json& f = c["metrics"]["coverage_time_s_both_finish"];
  EXPECT_EQ(f["n"], 3);
  EXPECT_DOUBLE_EQ(f["mean"].get<double>(), -50.0 / 3.0);
  EXPECT_DOUBLE_EQ(c["metrics"]["overlap_cells"]["mean"].get<double>(), -0.75);
  // With faults − without, per algorithm: SERT-DQN+ seed 0 {+10, +10}, seed 1 {0, +1680}.
  ASSERT_EQ(p["faults_vs_nofault"].size(), 2u);
  const json& fp = p["faults_vs_nofault"][0];
  EXPECT_EQ(fp["algo"], "sert-dqn+");
  EXPECT_DOUBLE_EQ(fp["metrics"]["coverage_time_s"]["mean"].get<double>(), 1700.0 / 4.0);
  EXPECT_EQ(fp["metrics"]["success"]["losses"], 1);  // one failure that the fault-free run avoids
  const std::string md = PairedMarkdown(p);
  EXPECT_THAT(md, HasSubstr("## Paired comparisons"));
  EXPECT_THAT(md, HasSubstr("| lossy | coverage_time_s | 4 | -12.5 ±"));
  EXPECT_THAT(md, HasSubstr("| 2 / 2 / 0 |"));
  EXPECT_THAT(md, HasSubstr("lossy / sert-dqn |"));
}

TEST(Paired, NothingWithoutFaultFreeBaselines) {
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].key = "c";
  json r = {{"condition", "c"}, {"algo", "sert-dqn"}, {"seed", 0}, {"status", "done"}};
  r["episodes"] = json::array({Episode(0, 100, 1, true)});
  const json p = PairedSummary(spec, {r});
  EXPECT_TRUE(p["plus_vs_stale"].empty());
  EXPECT_TRUE(p["faults_vs_nofault"].empty());
  EXPECT_EQ(PairedMarkdown(p), "");
}

TEST(Paired, EpisodesOfOtherSeedsAreNotPaired) {
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].key = "c";
  spec.algorithms = {"sert-dqn+", "sert-dqn"};
  json other = Episode(1, 500, 1, true);
  other["episode_seed"] = 999;
  const std::vector<json> results = {
      RunResult("sert-dqn+", 0, {Episode(0, 110, 2, true), Episode(1, 130, 2, true)}, {}),
      RunResult("sert-dqn", 0, {Episode(0, 120, 3, true), other}, {}),
  };
  const json p = PairedSummary(spec, results);
  ASSERT_EQ(p["plus_vs_stale"].size(), 1u);
  EXPECT_EQ(p["plus_vs_stale"][0]["metrics"]["coverage_time_s"]["n"], 1);
}

TEST(Paired, TheLoopGuardAgainstThePlainExecutionOnEveryCondition) {
  // guard_vs_plain pairs sert-dqn+guard with sert-dqn+ (and sert-dqn-guard with sert-dqn) on
  // the same seeds and episodes, with or without a fault-free baseline.
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].key = "c";
  spec.conditions[0].label = "quiet";
  spec.algorithms = {"sert-dqn+", "sert-dqn+guard", "greedy"};
  const std::vector<json> results = {
      DoneRun("sert-dqn+", {Episode(0, 110, 2, true), Episode(1, 1800, 9, false)}),
      DoneRun("sert-dqn+guard", {Episode(0, 110, 2, true), Episode(1, 200, 4, true)}),
  };
  const json p = PairedSummary(spec, results);
  EXPECT_TRUE(p["plus_vs_stale"].empty());
  ASSERT_EQ(p["guard_vs_plain"].size(), 1u);
  const json& g = p["guard_vs_plain"][0];
  EXPECT_EQ(g["a"], "sert-dqn+guard");
  EXPECT_EQ(g["b"], "sert-dqn+");
  const json& t = g["metrics"]["coverage_time_s"];
  EXPECT_EQ(t["n"], 2);
  EXPECT_DOUBLE_EQ(t["mean"].get<double>(), -800.0);  // {0, -1600}
  EXPECT_EQ(t["wins"], 1);
  EXPECT_EQ(t["ties"], 1);
  EXPECT_EQ(g["metrics"]["success"]["wins"], 1);
  EXPECT_EQ(g["metrics"]["coverage_time_s_both_finish"]["n"], 1);
  EXPECT_THAT(PairedMarkdown(p), HasSubstr("quiet / sert-dqn+guard − sert-dqn+ | coverage_time_s"));
  // Without its plain counterpart in the spec, no pair.
  spec.algorithms = {"sert-dqn+guard", "greedy"};
  EXPECT_FALSE(PairedSummary(spec, results).contains("guard_vs_plain"));
}

TEST(Paired, InASpecOfPlannersOnlyTheFirstAgainstTheOthers) {
  // No learned algorithm to compare: the first planner is, with each other one, and no planner
  // with itself; the report names the section by what is compared.
  ExperimentSpec spec = testing::TinySpec();
  spec.conditions.resize(1);
  spec.conditions[0].key = "c";
  spec.conditions[0].label = "rooms";
  spec.algorithms = {"rollout-latency", "rollout", "greedy"};
  const std::vector<json> results = {
      DoneRun("rollout-latency", {Episode(0, 100, 2, true), Episode(1, 120, 3, true)}),
      DoneRun("rollout", {Episode(0, 130, 4, true), Episode(1, 120, 3, true)}),
      DoneRun("greedy", {Episode(0, 90, 1, true), Episode(1, 150, 6, true)}),
  };
  const json p = PairedSummary(spec, results);
  ASSERT_EQ(p["learned_vs_planners"].size(), 2u);
  const json& vs_rollout = p["learned_vs_planners"][0];
  EXPECT_EQ(vs_rollout["a"], "rollout-latency");
  EXPECT_EQ(vs_rollout["b"], "rollout");
  EXPECT_DOUBLE_EQ(vs_rollout["metrics"]["coverage_time_s"]["mean"].get<double>(), -15.0);
  const json& vs_greedy = p["learned_vs_planners"][1];
  EXPECT_EQ(vs_greedy["b"], "greedy");
  EXPECT_DOUBLE_EQ(vs_greedy["metrics"]["coverage_time_s"]["mean"].get<double>(), -10.0);
  EXPECT_EQ(vs_greedy["metrics"]["coverage_time_s"]["wins"], 1);
  EXPECT_EQ(vs_greedy["metrics"]["coverage_time_s"]["losses"], 1);
  const std::string md = PairedMarkdown(p);
  EXPECT_THAT(md, HasSubstr("The first planner − the others"));
  EXPECT_THAT(md, HasSubstr("rooms / rollout-latency − greedy | coverage_time_s"));
  // With a learned algorithm in the spec, only it is compared with the planners.
  spec.algorithms = {"sert-dqn", "rollout-latency", "greedy"};
  EXPECT_FALSE(PairedSummary(spec, results).contains("learned_vs_planners"));
}

}  // namespace
}  // namespace sert::experiments
