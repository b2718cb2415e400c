// UAV failures (at a step, after covering k cells, random) and random comm-loss schedules
// (DESIGN.md §2 "Faults"), traced by hand.
#include <gtest/gtest.h>

#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

FailureSpec AtStep(int uav, int step) { return {.uav = uav, .at_step = step, .after_cells = -1}; }
FailureSpec AfterCells(int uav, int k) { return {.uav = uav, .at_step = -1, .after_cells = k}; }

TEST(Failure, AtStepStopsTheUavBeforeItActs) {
  ScenarioConfig cfg = AsciiScenario("......\n......\n", {{0, 0}, {1, 5}});
  cfg.faults.failure.push_back(AtStep(1, 2));
  Env env = MakeEnv(cfg);
  EXPECT_TRUE(env.alive(1));
  StepJoint(env, {kR, kL});
  EXPECT_TRUE(env.alive(1));
  EXPECT_EQ(env.num_alive(), 2);
  StepJoint(env, {kR, kL});  // UAV 1 flies step 1, then fails
  EXPECT_EQ(env.pos(1), P(1, 3));
  EXPECT_FALSE(env.alive(1));
  EXPECT_FALSE(env.connected(1));
  EXPECT_EQ(env.num_alive(), 1);
  EXPECT_EQ(env.metrics().uavs_failed, 1);
  EXPECT_FALSE(env.done());  // UAV 0 carries on
  EXPECT_THROW(env.Choose(1, kL), InputError);
  env.Choose(0, kR);
  env.Step();  // only alive UAVs must choose
  EXPECT_FALSE(env.last_step(1).acted);
  EXPECT_FLOAT_EQ(env.last_step(1).reward, 0.0f);
  EXPECT_TRUE(env.Covered(P(1, 4)));  // its cells stay covered
  EXPECT_TRUE(env.Covered(P(1, 3)));
  EXPECT_EQ(env.covered_count(), 7);
  EXPECT_EQ(env.metrics().path_length_m[1], 400.0);
}

TEST(Failure, AtStepZeroFailsAtReset) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.failure.push_back(AtStep(0, 0));
  Env env = MakeEnv(cfg);
  EXPECT_FALSE(env.alive(0));
  EXPECT_TRUE(env.alive(1));
  EXPECT_TRUE(env.Covered(P(0, 0)));
  EXPECT_EQ(env.KnownPos(1, 0), kNoPos);
  EXPECT_EQ(CdmAt(env, 1, 0, 0), kCov);  // its start cell reached the UGV
}

TEST(Failure, AfterCoveringKCells) {
  // UAV 0 fails right after the step in which it newly covers its 2nd cell; overlaps and
  // blocked steps do not count, nor does its start cell.
  ScenarioConfig cfg = AsciiScenario("......\n......\n", {{0, 0}, {1, 5}});
  cfg.faults.failure.push_back(AfterCells(0, 2));
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR, kL});  // [0,1] new (1)
  EXPECT_TRUE(env.alive(0));
  StepJoint(env, {kL, kL});  // overlap
  EXPECT_TRUE(env.alive(0));
  StepJoint(env, {kR, kR});  // overlap
  EXPECT_TRUE(env.alive(0));
  const float joint = StepJoint(env, {kR, kL});  // [0,2] new (2) -> fails after this step
  EXPECT_FALSE(env.alive(0));
  EXPECT_EQ(env.metrics().new_cells_per_uav[0], 2);
  EXPECT_EQ(env.pos(0), P(0, 2));
  EXPECT_TRUE(env.Covered(P(0, 2)));
  // It acted in that step and is rewarded for it (not the last step: UAV 1 is left).
  EXPECT_TRUE(env.last_step(0).acted);
  EXPECT_FLOAT_EQ(env.last_step(0).reward, 0.0f);
  EXPECT_FLOAT_EQ(joint, env.last_step(0).reward + env.last_step(1).reward);
  EXPECT_FALSE(env.done());
  EXPECT_EQ(env.metrics().uavs_failed, 1);
  EXPECT_EQ(CdmAt(env, 1, 0, 2), kCov);  // the others know the cell is covered
}

TEST(Failure, AfterZeroCellsFailsAtReset) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.failure.push_back(AfterCells(1, 0));
  Env env = MakeEnv(cfg);
  EXPECT_TRUE(env.alive(0));
  EXPECT_FALSE(env.alive(1));
}

TEST(Failure, EarliestScriptedFailureWins) {
  ScenarioConfig cfg = AsciiScenario("......\n", {{0, 0}, {0, 5}});
  cfg.faults.failure.push_back(AtStep(0, 5));
  cfg.faults.failure.push_back(AtStep(0, 2));
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR, kL});
  StepJoint(env, {kL, kR});
  EXPECT_FALSE(env.alive(0));
  EXPECT_EQ(env.metrics().uavs_failed, 1);
}

TEST(Failure, LastUavFailingEndsTheEpisode) {
  ScenarioConfig cfg = AsciiScenario(".....\n", {{0, 0}});
  cfg.faults.failure.push_back(AtStep(0, 2));
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR});
  EXPECT_FLOAT_EQ(env.last_step(0).reward, 0.0f);
  const float r = StepJoint(env, {kR});
  EXPECT_TRUE(env.done());
  EXPECT_TRUE(env.metrics().all_failed);
  EXPECT_TRUE(env.terminal());
  EXPECT_FALSE(env.success());
  EXPECT_FALSE(env.truncated());
  // The step it failed after is the last one (K_f): a new cell pays +1.
  EXPECT_FLOAT_EQ(r, 1.0f);
  EXPECT_EQ(env.metrics().steps, 2);
  EXPECT_DOUBLE_EQ(env.metrics().coverage_time_s, 20.0);
  EXPECT_DOUBLE_EQ(env.metrics().mission_time_s, 20.0);
  EXPECT_EQ(env.metrics().covered_cells, 3);
  EXPECT_DOUBLE_EQ(env.metrics().covered_fraction, 0.6);
  EXPECT_THROW(env.Step(), InputError);
}

TEST(Failure, AllFailedOnlyWhenNoUavIsLeft) {
  ScenarioConfig cfg = AsciiScenario("......\n", {{0, 0}, {0, 5}});
  cfg.faults.failure.push_back(AfterCells(0, 1));
  cfg.faults.failure.push_back(AtStep(1, 3));
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR, kL});  // UAV 0 covers [0,1] and fails; UAV 1 -> [0,4]
  EXPECT_FALSE(env.alive(0));
  EXPECT_FALSE(env.done());
  StepJoint(env, {kR, kR});  // UAV 1 -> [0,5]; UAV 0's entry is ignored
  EXPECT_FALSE(env.done());
  StepJoint(env, {kR, kL});  // UAV 1 -> [0,4], then fails
  EXPECT_TRUE(env.done());
  EXPECT_TRUE(env.metrics().all_failed);
  EXPECT_FALSE(env.metrics().all_left);
  EXPECT_TRUE(env.terminal());
  EXPECT_EQ(env.metrics().uavs_failed, 2);
  EXPECT_EQ(env.metrics().uavs_retired, 0);
  EXPECT_EQ(env.covered_count(), 4);
  EXPECT_FLOAT_EQ(env.last_step(1).reward, -0.9f);  // an overlap at K_f
}

TEST(Failure, SuccessOnTheFailureStepIsASuccess) {
  ScenarioConfig cfg = AsciiScenario("...\n", {{0, 0}});
  cfg.faults.failure.push_back(AtStep(0, 2));
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR});
  StepJoint(env, {kR});
  EXPECT_TRUE(env.success());
  EXPECT_FALSE(env.metrics().all_failed);
  EXPECT_TRUE(env.terminal());
}

TEST(Failure, UavIndexMustExist) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.failure.push_back(AtStep(2, 1));
  try {
    World::Make(cfg);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("faults.failure[0].uav = 2"), std::string::npos)
        << e.what();
  }
  ScenarioConfig loss = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  loss.faults.comm_loss.push_back({.uav = 3, .start_step = 0, .end_step = 2});
  EXPECT_THROW(World::Make(loss), InputError);
}

// A fault schedule as text: loss windows over the horizon and the failure step per UAV.
std::string Schedule(Env& env, uint64_t seed) {
  env.Reset(seed);
  std::string out;
  for (int i = 0; i < env.num_uavs(); ++i) {
    for (int t = 0; t < env.world().max_steps(); ++t) out += env.InLossWindow(i, t) ? 'x' : '.';
    out += '\n';
  }
  // Failure steps: play a fixed legal pattern and note when each UAV dies.
  Rng rng(7);
  std::vector<int> died(static_cast<size_t>(env.num_uavs()), -1);
  while (!env.done()) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (env.alive(i)) env.Choose(i, RandomLegal(env, i, rng));
    }
    env.Step();
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (!env.alive(i) && died[static_cast<size_t>(i)] < 0)
        died[static_cast<size_t>(i)] = env.step();
    }
  }
  for (int d : died) out += fmt::format("{} ", d);
  return out;
}

TEST(RandomFaults, SameSeedSameSchedule) {
  ScenarioConfig cfg = PresetConfig("paper-small");
  cfg.faults.random_comm_loss_rate = 0.05;
  cfg.faults.random_comm_loss_min_steps = 2;
  cfg.faults.random_comm_loss_max_steps = 4;
  cfg.faults.random_failure_rate = 0.02;
  cfg.fleet.endurance_s = 600;  // 60 steps, so most failures fall in the episode
  Env env(World::Make(cfg));
  const std::string a = Schedule(env, 11);
  EXPECT_EQ(Schedule(env, 11), a);
  int differ = 0;
  for (uint64_t seed = 12; seed < 22; ++seed) differ += Schedule(env, seed) != a ? 1 : 0;
  EXPECT_EQ(differ, 10);
  // Windows last 2-4 steps and never overlap (a gap of at least one step between them).
  int windows = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    env.Reset(seed);
    for (int i = 0; i < env.num_uavs(); ++i) {
      int run = 0;
      for (int t = 0; t <= env.world().max_steps() + 4; ++t) {
        if (env.InLossWindow(i, t)) {
          ++run;
        } else {
          if (run > 0) {
            EXPECT_GE(run, 2);
            EXPECT_LE(run, 4);
            ++windows;
          }
          run = 0;
        }
      }
    }
  }
  EXPECT_GT(windows, 20);  // about 0.05 / (1 + 0.05 * 3) * 60 * 2 * 10 = 52 expected
}

TEST(RandomFaults, RatesAreRoughlyHonoured) {
  ScenarioConfig cfg = PresetConfig("paper-small");
  cfg.faults.random_comm_loss_rate = 0.1;
  cfg.faults.random_comm_loss_min_steps = 1;
  cfg.faults.random_comm_loss_max_steps = 1;
  Env env(World::Make(cfg));
  // Windows of length 1 start with probability 0.1 at each step not right after a window:
  // the expected share of lost steps is 0.1 / 1.1 = 0.0909.
  int lost = 0;
  int total = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env.Reset(seed);
    for (int i = 0; i < env.num_uavs(); ++i) {
      for (int t = 0; t < env.world().max_steps(); ++t) {
        lost += env.InLossWindow(i, t) ? 1 : 0;
        ++total;
      }
    }
  }
  EXPECT_NEAR(static_cast<double>(lost) / total, 0.1 / 1.1, 0.01);
}

// fleet.fly_min: a fleet of a random size per episode, the others grounded from the start.
ScenarioConfig OpenFleet(int uavs, int fly_min) {
  ScenarioConfig cfg =
      AsciiScenario("....................\n....................\n....................\n", {});
  cfg.fleet.uavs = uavs;
  cfg.fleet.fly_min = fly_min;
  return cfg;
}

TEST(FleetDraw, GroundedUavsAreAbsentFromTheStart) {
  Env env = MakeEnv(OpenFleet(8, 2));
  std::array<int, 9> sizes{};
  std::array<int, 8> grounded_slot{};
  for (uint64_t seed = 0; seed < 400; ++seed) {
    env.Reset(seed);
    const int flying = env.num_alive();
    ASSERT_GE(flying, 2);
    ASSERT_LE(flying, 8);
    ++sizes[static_cast<size_t>(flying)];
    // Only the flying UAVs' start cells are covered; a grounded UAV is no failure and no
    // UAV knows of it.
    EXPECT_EQ(env.covered_count(), flying);
    EXPECT_EQ(env.metrics().uavs_failed, 0);
    for (int j = 0; j < 8; ++j) {
      if (env.alive(j)) continue;
      ++grounded_slot[static_cast<size_t>(j)];
      EXPECT_FALSE(env.Covered(env.pos(j)));
      EXPECT_FALSE(env.connected(j));
      for (int i = 0; i < 8; ++i) {
        if (env.alive(i)) {
          EXPECT_EQ(env.KnownPos(i, j), kNoPos);
        }
      }
    }
  }
  for (int n = 2; n <= 8; ++n) EXPECT_GT(sizes[static_cast<size_t>(n)], 25) << n << " UAVs";
  for (int j = 0; j < 8; ++j) EXPECT_GT(grounded_slot[static_cast<size_t>(j)], 50) << "slot " << j;
}

TEST(FleetDraw, TheFleetFollowsTheSeedAndLeavesTheOtherDrawsAlone) {
  ScenarioConfig drawn = OpenFleet(6, 1);
  ScenarioConfig all = OpenFleet(6, 0);
  ScenarioConfig full = OpenFleet(6, 6);  // fly_min = uavs draws nothing
  for (ScenarioConfig* c : {&drawn, &all, &full}) {
    c->faults.random_comm_loss_rate = 0.05;
    c->faults.random_comm_loss_min_steps = 2;
    c->faults.random_comm_loss_max_steps = 4;
  }
  Env a = MakeEnv(drawn), b = MakeEnv(drawn), c = MakeEnv(all), d = MakeEnv(full);
  for (uint64_t seed = 0; seed < 50; ++seed) {
    a.Reset(seed);
    b.Reset(seed);
    c.Reset(seed);
    d.Reset(seed);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(a.alive(i), b.alive(i));
      EXPECT_TRUE(c.alive(i));
      EXPECT_TRUE(d.alive(i));
      // The starts and the loss windows are those of the whole fleet.
      EXPECT_EQ(a.pos(i), c.pos(i));
      EXPECT_EQ(d.pos(i), c.pos(i));
      for (int t = 0; t < 60; ++t) EXPECT_EQ(a.InLossWindow(i, t), c.InLossWindow(i, t));
    }
  }
}

TEST(FleetDraw, FlyMinAboveTheFleetIsRefused) {
  ScenarioConfig cfg = OpenFleet(3, 4);
  try {
    MakeEnv(cfg);
    FAIL() << "fly_min > uavs accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fleet.fly_min = 4 exceeds fleet.uavs = 3"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sert::world
