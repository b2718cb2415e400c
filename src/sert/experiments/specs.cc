// The paper's experiments (see specs.h). Where the paper leaves a setting open (the x values
// of Fig. 8, the fleet of Fig. 8-10, when the comm losses of Table 2 happen) the choice is
// written in the spec's description, so report.md carries it. This file holds the learning
// experiments (Fig. 3-14, paper §5.2-5.6) and the pieces every spec is built from
// (spec_parts.h); the fault experiments (§5.7) are fault_specs.cc.
#include "sert/experiments/specs.h"

#include <fmt/format.h>

#include "sert/core/error.h"
#include "sert/experiments/spec_parts.h"

namespace sert::experiments {

namespace spec_parts {

Size Full(int seeds, int episodes) {
  Size s;
  s.seeds = seeds;
  s.train_episodes = episodes;
  s.eval_episodes = kEvalEpisodes;
  return s;
}

Size Quick(std::vector<std::string> conditions, std::vector<std::string> overrides) {
  Size s;
  s.seeds = kQuickSeeds;
  s.train_episodes = kQuickEpisodes;
  s.eval_episodes = kQuickEval;
  s.conditions = std::move(conditions);
  s.overrides = std::move(overrides);
  s.small_teacher = true;
  return s;
}

std::string Area(int metres) {
  return fmt::format("area.width_m={}", metres);  // paired with AreaH
}
std::string AreaH(int metres) { return fmt::format("area.height_m={}", metres); }

Condition Uavs(int n, const std::string& panel) {
  Condition c;
  c.key = fmt::format("uavs{}", n);
  c.label = fmt::format("{} UAV{}", n, n == 1 ? "" : "s");
  c.panel = panel;
  c.x = n;
  c.overrides = {fmt::format("fleet.uavs={}", n)};
  return c;
}

Condition Obstacles(int n, const std::string& panel) {
  Condition c;
  c.key = fmt::format("obstacles{}", n);
  c.label = fmt::format("{} obstacle{}", n, n == 1 ? "" : "s");
  c.panel = panel;
  c.x = n;
  c.overrides = {fmt::format("map.obstacles={}", n)};
  return c;
}

Condition AreaSide(int metres, int uavs, const std::string& panel) {
  Condition c;
  c.key = fmt::format("area{}", metres);
  c.label = fmt::format("{} × {} m", metres, metres);
  c.panel = panel;
  c.x = metres;
  c.overrides = {Area(metres), AreaH(metres), fmt::format("fleet.uavs={}", uavs)};
  return c;
}

Plot MetricPlot(const std::string& file, const std::string& panel, const std::string& metric,
                const std::string& title) {
  return Plot{file, "metric_vs_x", panel, metric, title};
}

}  // namespace spec_parts

namespace {

using spec_parts::Area;
using spec_parts::AreaH;
using spec_parts::AreaSide;
using spec_parts::Full;
using spec_parts::MetricPlot;
using spec_parts::Obstacles;
using spec_parts::Quick;
using spec_parts::Uavs;

std::vector<ExperimentSpec> BuildSpecs() {
  std::vector<ExperimentSpec> specs;

  {  // ---- Fig. 3: replay variants × fleet size (§5.2) ----
    ExperimentSpec s;
    s.name = "fig3";
    s.title = "Task completion time and average reward vs. number of UAVs";
    s.paper_section = "5.2";
    s.description =
        "SERT-DQN with similarity-based, shared uniform and independent experience replay on "
        "1000 × 1000 m (5 × 5 cells) with one random obstacle per episode, 2, 4 and 5 UAVs.";
    for (int n : {2, 4, 5}) s.conditions.push_back(Uavs(n));
    s.axes = {{"fleet", "number of UAVs", ""}};
    s.algorithms = {"sert-dqn", "sert-dqn-shared", "sert-dqn-independent", "greedy", "rollout"};
    s.metrics = {"coverage_time_s", "joint_return", "success"};
    s.plots = {MetricPlot("completion_time", "fleet", "coverage_time_s", "Task completion time"),
               MetricPlot("reward", "fleet", "joint_return", "Average reward (evaluation)"),
               Plot{"learning_curves", "learning_curve", "", "return", "Training return"}};
    s.paper_claim =
        "similarity-based replay gives the shortest completion time and the highest reward, "
        "more clearly as the fleet grows";
    s.full = Full(5, 2000);
    s.quick = Quick({"uavs2", "uavs4"});
    specs.push_back(s);
  }
  {  // ---- Fig. 4: λ sensitivity (§5.3) ----
    ExperimentSpec s;
    s.name = "fig4";
    s.title = "The variation of the average reward with respect to λ";
    s.paper_section = "5.3";
    s.description =
        "SERT-DQN with a constant λ from 0.1 to 0.9 (learner.lambda), 2 UAVs, 1000 × 1000 m, one "
        "random obstacle.";
    for (int k = 1; k <= 9; ++k) {
      Condition c;
      c.key = fmt::format("lambda0.{}", k);
      c.label = fmt::format("λ = 0.{}", k);
      c.panel = "lambda";
      c.x = k / 10.0;
      c.overrides = {fmt::format("learner.lambda=0.{}", k)};
      c.only_algorithms = {"sert-dqn"};
      s.conditions.push_back(c);
    }
    // The references do not depend on λ: one condition holds them.
    s.conditions.front().only_algorithms = {"sert-dqn", "greedy", "rollout"};
    s.axes = {{"lambda", "λ", ""}};
    s.algorithms = {"sert-dqn", "greedy", "rollout"};
    s.metrics = {"joint_return", "coverage_time_s", "success"};
    s.plots = {MetricPlot("reward_vs_lambda", "lambda", "joint_return", "Average reward vs λ"),
               Plot{"learning_curves", "learning_curve", "", "return", "Training return by λ"}};
    s.paper_claim = "λ around 0.6 gives the highest reward and the most stable learning";
    s.full = Full();
    s.quick = Quick({"lambda0.1", "lambda0.6", "lambda0.9"});
    specs.push_back(s);
  }
  {  // ---- Fig. 5-6: paths, MADQN vs SERT-DQN (§5.4) ----
    ExperimentSpec s;
    s.name = "fig5-6";
    s.title = "Coverage paths with MADQN (Fig. 5) and SERT-DQN (Fig. 6), two UAVs";
    s.paper_section = "5.4";
    s.description =
        "Paths of two UAVs on 1000 × 1000 m with one random obstacle, MADQN against SERT-DQN; the "
        "pictures show evaluation episode 0 of seed 0.";
    Condition c = Uavs(2);
    s.conditions = {c};
    s.axes = {{"fleet", "number of UAVs", ""}};
    s.algorithms = {"sert-dqn", "madqn", "greedy", "rollout"};
    s.metrics = {"coverage_time_s", "overlap_cells", "success"};
    s.plots = {Plot{"paths", "paths", "", "", "Coverage paths"},
               Plot{"overlap", "bar", "", "overlap_cells", "Overlapped cells"}};
    s.paper_claim = "MADQN's paths overlap more than SERT-DQN's";
    s.full = Full();
    s.quick = Quick();
    specs.push_back(s);
  }
  {  // ---- Fig. 7: completion time vs fleet size (§5.5) ----
    ExperimentSpec s;
    s.name = "fig7";
    s.title = "Mission completion time with increasing number of UAVs";
    s.paper_section = "5.5";
    s.description =
        "SERT-DQN against MADQN, 1 to 5 UAVs, 1000 × 1000 m, one random obstacle; "
        "sert-dqn-guard flies SERT-DQN's networks through the loop guard (not in the paper).";
    for (int n = 1; n <= 5; ++n) s.conditions.push_back(Uavs(n));
    s.axes = {{"fleet", "number of UAVs", ""}};
    s.algorithms = {"sert-dqn", "sert-dqn-guard", "madqn", "greedy", "rollout"};
    s.metrics = {"coverage_time_s", "mission_time_s", "success", "overlap_cells"};
    s.plots = {
        MetricPlot("completion_time", "fleet", "coverage_time_s", "Mission completion time")};
    s.paper_claim =
        "SERT-DQN completes faster than MADQN at every fleet size, one UAV included, and the "
        "time falls as UAVs are added";
    s.full = Full();
    s.quick = Quick({"uavs1", "uavs3"});
    specs.push_back(s);
  }
  {  // ---- Fig. 8: completion time vs area (§5.5) ----
    ExperimentSpec s;
    s.name = "fig8";
    s.title = "Mission completion time with increasing target area size";
    s.paper_section = "5.5";
    s.description =
        "SERT-DQN against MADQN with 3 UAVs and one random obstacle on square areas of 1000, "
        "1500, 2000, 2500 and 3000 m (200 m cells; the paper gives neither its sizes nor its "
        "fleet for this figure).";
    for (int m : {1000, 1500, 2000, 2500, 3000}) s.conditions.push_back(AreaSide(m, 3));
    s.axes = {{"area", "side of the square area", "m"}};
    s.algorithms = {"sert-dqn", "madqn", "greedy", "rollout"};
    s.metrics = {"coverage_time_s", "mission_time_s", "success"};
    s.plots = {MetricPlot("completion_time", "area", "coverage_time_s", "Mission completion time")};
    s.paper_claim = "SERT-DQN completes faster than MADQN at every area size";
    s.full = Full();
    s.quick = Quick({"area1000", "area1500"});
    specs.push_back(s);
  }
  {  // ---- Fig. 9-10: overlap vs fleet and area (§5.5) ----
    ExperimentSpec s;
    s.name = "fig9-10";
    s.title = "Overlap area with increasing number of UAVs (Fig. 9) and area size (Fig. 10)";
    s.paper_section = "5.5";
    s.description =
        "Overlap area (entries into covered cells × cell area) of SERT-DQN and MADQN: 1 to 5 "
        "UAVs on 1000 × 1000 m (panel fleet) and 3 UAVs on squares of 1000 to 3000 m (panel "
        "area), one random obstacle.";
    for (int n = 1; n <= 5; ++n) s.conditions.push_back(Uavs(n));
    for (int m : {1000, 1500, 2000, 2500, 3000}) s.conditions.push_back(AreaSide(m, 3));
    s.axes = {{"fleet", "number of UAVs", ""}, {"area", "side of the square area", "m"}};
    s.algorithms = {"sert-dqn", "madqn", "greedy", "rollout"};
    s.metrics = {"overlap_area_m2", "overlap_cells", "success"};
    s.plots = {MetricPlot("overlap_vs_fleet", "fleet", "overlap_area_m2", "Overlap area (Fig. 9)"),
               MetricPlot("overlap_vs_area", "area", "overlap_area_m2", "Overlap area (Fig. 10)")};
    s.paper_claim = "SERT-DQN overlaps less than MADQN at every fleet size and area size";
    s.full = Full();
    s.quick = Quick({"uavs2", "area1500"});
    specs.push_back(s);
  }
  {  // ---- Fig. 11-12: coverage rate over time (§5.5) ----
    ExperimentSpec s;
    s.name = "fig11-12";
    s.title = "Coverage rate with two UAVs (Fig. 11) and three UAVs (Fig. 12)";
    s.paper_section = "5.5";
    s.description =
        "Covered fraction against mission time for SERT-DQN and MADQN with 2 and 3 UAVs on "
        "1000 × 1000 m, one random obstacle (mean over evaluation episodes and seeds; an "
        "episode that has ended keeps its final value).";
    s.conditions = {Uavs(2, "uavs2"), Uavs(3, "uavs3")};
    s.axes = {{"uavs2", "mission time", "s"}, {"uavs3", "mission time", "s"}};
    s.algorithms = {"sert-dqn", "madqn", "greedy", "rollout"};
    s.metrics = {"covered_fraction", "coverage_time_s", "success"};
    s.plots = {Plot{"coverage_rate_2uavs", "coverage_curve", "uavs2", "", "Coverage rate, 2 UAVs"},
               Plot{"coverage_rate_3uavs", "coverage_curve", "uavs3", "", "Coverage rate, 3 UAVs"}};
    s.paper_claim = "SERT-DQN covers faster than MADQN with two UAVs and the gap widens with three";
    s.full = Full();
    s.quick = Quick();
    specs.push_back(s);
  }
  {  // ---- Fig. 13: coverage at 100 s vs obstacles (§5.5) ----
    ExperimentSpec s;
    s.name = "fig13";
    s.title = "Coverage rate after 100 s under an increasing number of obstacles";
    s.paper_section = "5.5";
    s.description =
        "Covered fraction 100 s into the mission, 2 UAVs on 1000 × 1000 m with 2, 3, 4 and 5 "
        "random single-cell obstacles, SERT-DQN against MADQN.";
    for (int n = 2; n <= 5; ++n) s.conditions.push_back(Obstacles(n));
    s.axes = {{"obstacles", "number of obstacles", ""}};
    s.algorithms = {"sert-dqn", "madqn", "greedy", "rollout"};
    s.metrics = {kCoverageAt100s, "coverage_time_s", "success"};
    s.plots = {
        MetricPlot("coverage_at_100s", "obstacles", kCoverageAt100s, "Coverage rate after 100 s")};
    s.paper_claim = "SERT-DQN keeps a higher coverage rate than MADQN as obstacles are added";
    s.full = Full();
    s.quick = Quick({"obstacles2", "obstacles5"});
    specs.push_back(s);
  }
  {  // ---- Fig. 14: SERT-DQN vs QMIX at scale (§5.6) ----
    ExperimentSpec s;
    s.name = "fig14";
    s.title = "Task completion time comparison between SERT-DQN and QMIX";
    s.paper_section = "5.6";
    s.description =
        "SERT-DQN against QMIX on 3000 × 3000 m (15 × 15 cells) with five random obstacles per "
        "episode, 2 to 5 UAVs, 10 runs of 3000 training episodes (the quick size uses "
        "1400 × 1400 m).";
    s.overrides = {Area(3000), AreaH(3000), "map.obstacles=5"};
    for (int n = 2; n <= 5; ++n) s.conditions.push_back(Uavs(n));
    s.axes = {{"fleet", "number of UAVs", ""}};
    s.algorithms = {"sert-dqn", "qmix", "greedy", "rollout"};
    s.metrics = {"coverage_time_s", "mission_time_s", "success"};
    s.plots = {MetricPlot("completion_time", "fleet", "coverage_time_s", "Task completion time")};
    s.paper_claim =
        "SERT-DQN completes faster than QMIX at every fleet size; from 2 to 5 UAVs its time "
        "falls by about 40 %";
    s.full = Full(10);
    s.quick = Quick({"uavs2", "uavs3"}, {Area(1400), AreaH(1400)});
    specs.push_back(s);
  }
  for (ExperimentSpec& s : spec_parts::FaultSpecs()) specs.push_back(std::move(s));
  for (ExperimentSpec& s : spec_parts::LayoutSpecs()) specs.push_back(std::move(s));
  return specs;
}

}  // namespace

const std::vector<ExperimentSpec>& PaperSpecs() {
  static const std::vector<ExperimentSpec> kSpecs = BuildSpecs();
  return kSpecs;
}

const ExperimentSpec& FindSpec(const std::string& name) {
  std::string known;
  for (const ExperimentSpec& s : PaperSpecs()) {
    if (s.name == name) return s;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  ThrowInput("unknown experiment '{}' (known: {})", name, known);
}

}  // namespace sert::experiments
