// Plan replay: a valid plan gives the hand-traced trajectory and metrics; every malformed
// plan and every run-time plan error is an InputError that names where it happened.
#include "sert/planners/plan_replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "test_util.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using ::testing::HasSubstr;
using world::Env;
using world::World;

// UAV 0 at (0,0), UAV 1 at (2,2) on an open 3x3 map.
std::shared_ptr<const World> TwoCornerWorld() {
  const std::string map = test::WriteTempFile("corners.txt", "U..\n...\n..U\n");
  return World::Make(test::MapScenario(map, 2));
}

// Covers the 3x3 map in 4 steps; UAV 1's last move re-enters (0,0), UAV 0's start.
constexpr const char* kPlan =
    "step,uav,action\n"
    "0,0,right\n0,1,left\n"
    "1,0,right\n1,1,left\n"
    "2,0,down\n2,1,up\n"
    "3,0,left\n3,1,up\n"
    "4,0,up\n4,1,down\n";  // never reached: the map is covered after step 3

using testutil::ErrorOf;

TEST(PlanReplay, ValidPlanGivesTheTracedTrajectoryAndMetrics) {
  auto world = TwoCornerWorld();
  Env env(world);
  PlanPolicy plan = PlanPolicy::Parse(kPlan, "corners.csv", 2);
  EXPECT_EQ(plan.num_steps(), 5);
  EXPECT_EQ(plan.num_entries(), 10);
  CsvTrace trace;
  const EpisodeMetrics m = RunEpisode(env, plan, 1, &trace);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.steps, 4);
  EXPECT_DOUBLE_EQ(m.coverage_time_s, 40.0);  // 200 m cells at 20 m/s
  EXPECT_EQ(m.overlap_cells, 1);              // UAV 1 re-enters (0,0)
  EXPECT_EQ(m.overlap_per_uav, (std::vector<int>{0, 1}));
  EXPECT_EQ(m.new_cells_per_uav, (std::vector<int>{4, 3}));
  EXPECT_EQ(m.collisions_uav + m.collisions_obstacle, 0);
  // Rewards: 0 before the last step; at k = K_f +1.0 for a new cell, -0.9 for an overlap.
  EXPECT_NEAR(m.joint_return, 0.1, 1e-6);
  // LB = max(ceil((9 - 2) / 2), 2) = 4: the plan is optimal.
  EXPECT_EQ(m.lb_steps, 4);
  EXPECT_DOUBLE_EQ(m.lb_s, 40.0);
  EXPECT_DOUBLE_EQ(m.lb_gap, 0.0);
  // The columns after `covered`: all alive, none returned, UAV 1's last move an overlap, all
  // heard, no prediction; no obstacle; the layout on the first row.
  EXPECT_EQ(trace.text(),
            "episode,step,uav,row,col,action,blocked,reward,connected,covered,alive,returned,"
            "overlap,heard,pred_row,pred_col,predicted,reverted,known,layout\n"
            "0,0,0,0,1,right,0,0,1,4,1,0,0,1,-1,-1,,,,"
            "rows=3 cols=3 dt=10 cell=200 cover=9 ugv=1:1 starts=0:0;2:2 obstacles=\n"
            "0,0,1,2,1,left,0,0,1,4,1,0,0,1,-1,-1,,,,\n"
            "0,1,0,0,2,right,0,0,1,6,1,0,0,1,-1,-1,,,,\n"
            "0,1,1,2,0,left,0,0,1,6,1,0,0,1,-1,-1,,,,\n"
            "0,2,0,1,2,down,0,0,1,8,1,0,0,1,-1,-1,,,,\n"
            "0,2,1,1,0,up,0,0,1,8,1,0,0,1,-1,-1,,,,\n"
            "0,3,0,1,1,left,0,1,1,9,1,0,0,1,-1,-1,,,,\n"
            "0,3,1,0,0,up,0,-0.9,1,9,1,0,1,1,-1,-1,,,,\n");
}

TEST(PlanReplay, ParseErrorsNameFileAndLine) {
  auto parse = [](const std::string& text) {
    return ErrorOf([&] { PlanPolicy::Parse(text, "p.csv", 2); });
  };
  EXPECT_THAT(parse(""), HasSubstr("p.csv: empty plan"));
  EXPECT_THAT(parse("0,0,up\n"), HasSubstr("p.csv:1: expected the header"));
  EXPECT_THAT(parse("step,uav,action\n0,0\n"), HasSubstr("p.csv:2: malformed line '0,0'"));
  EXPECT_THAT(parse("step,uav,action\n0,0,up,1\n"), HasSubstr("p.csv:2: malformed line"));
  EXPECT_THAT(parse("step,uav,action\nx,0,up\n"), HasSubstr("p.csv:2: malformed step 'x'"));
  EXPECT_THAT(parse("step,uav,action\n-1,0,up\n"), HasSubstr("p.csv:2: malformed step '-1'"));
  EXPECT_THAT(parse("step,uav,action\n0,a,up\n"), HasSubstr("p.csv:2: malformed uav 'a'"));
  EXPECT_THAT(parse("step,uav,action\n0,0,up\n\n0,0,stay\n"),
              HasSubstr("p.csv:4: unknown action 'stay'"));
  EXPECT_THAT(parse("step,uav,action\n0,0,up\n0,0,down\n"),
              HasSubstr("p.csv:3: duplicate entry for step 0, uav 0 (first given on line 2)"));
  EXPECT_THAT(parse("step,uav,action\n0,2,up\n"), HasSubstr("p.csv:2: uav 2 is out of range"));
  EXPECT_THAT(parse("step,uav,action\n0,-1,up\n"), HasSubstr("p.csv:2: uav -1 is out of range"));
  // Whitespace and CRLF line ends are fine.
  EXPECT_EQ(PlanPolicy::Parse("step,uav,action\r\n 0 , 1 , left \r\n", "p.csv", 2).num_entries(),
            1);
}

TEST(PlanReplay, MaskedMoveNamesStepAndUav) {
  Env env(TwoCornerWorld());
  // UAV 1 moves up to (1,2) at step 0; `right` at step 1 leaves the grid.
  PlanPolicy plan = PlanPolicy::Parse("step,uav,action\n0,0,right\n0,1,up\n1,0,right\n1,1,right\n",
                                      "masked.csv", 2);
  const std::string msg = ErrorOf([&] { RunEpisode(env, plan, 1); });
  EXPECT_THAT(msg, HasSubstr("masked.csv"));
  EXPECT_THAT(msg, HasSubstr("step 1, UAV 1"));
  EXPECT_THAT(msg, HasSubstr("leaves the grid"));
}

TEST(PlanReplay, MissingActionNamesStepAndUav) {
  Env env(TwoCornerWorld());
  PlanPolicy plan =
      PlanPolicy::Parse("step,uav,action\n0,0,right\n0,1,left\n1,0,right\n", "short.csv", 2);
  const std::string msg = ErrorOf([&] { RunEpisode(env, plan, 1); });
  EXPECT_THAT(msg, HasSubstr("short.csv"));
  EXPECT_THAT(msg, HasSubstr("no action for UAV 1 at step 1"));
}

TEST(PlanReplay, FactoryLoadsPlanFiles) {
  auto world = TwoCornerWorld();
  const std::string path = test::WriteTempFile("plan.csv", kPlan);
  auto policy = MakePlanner("plan", *world, {path});
  Env env(world);
  EXPECT_TRUE(RunEpisode(env, *policy, 1).success);
  EXPECT_THAT(ErrorOf([&] { MakePlanner("plan", *world); }), HasSubstr("--plan FILE"));
  EXPECT_THAT(ErrorOf([&] { MakePlanner("plan", *world, {path + ".missing"}); }),
              HasSubstr("plan.csv.missing"));
  EXPECT_THAT(ErrorOf([&] { MakePlanner("greedy", *world, {path}); }),
              HasSubstr("only read by planner 'plan'"));
  EXPECT_THAT(ErrorOf([&] { MakePlanner("astar", *world); }),
              HasSubstr("unknown planner 'astar' (known planners: greedy, boustrophedon, "
                        "random, plan, optimal, optimal-online, rollout, rollout-latency)"));
  for (const std::string name :
       {"greedy", "boustrophedon", "random", "optimal", "optimal-online", "rollout"}) {
    EXPECT_EQ(MakePlanner(name, *world)->Name(), name);
  }
}

}  // namespace
}  // namespace sert::planners
