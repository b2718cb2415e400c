// The incremental merge of the exchange (world/map_merge.h) against whole-map merges
// (Env::SetMergeMode): two environments fly the same moves through comm losses, peer groups,
// a moving UGV out of range, failures, returns, a UGV prediction and mid-mission covered cells;
// after every step every UAV's CDM and own map, the UGV's CDM and every known position agree.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "common/test_helpers.h"
#include "sert/core/rng.h"
#include "sert/planners/greedy.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/world.h"

namespace sert::world {
namespace {

void ExpectSameKnowledge(const Env& a, const Env& b, const std::string& where) {
  const auto cells = static_cast<size_t>(a.rows() * a.cols());
  ASSERT_EQ(std::memcmp(a.ugv_cdm(), b.ugv_cdm(), cells), 0) << where << " UGV";
  for (int i = 0; i < a.num_uavs(); ++i) {
    ASSERT_EQ(std::memcmp(a.cdm(i), b.cdm(i), cells), 0) << where << " uav " << i;
    ASSERT_EQ(std::memcmp(a.self_cdm(i), b.self_cdm(i), cells), 0) << where << " uav " << i;
    ASSERT_EQ(a.UgvKnownPos(i), b.UgvKnownPos(i)) << where << " uav " << i;
    for (int j = 0; j < a.num_uavs(); ++j) {
      ASSERT_EQ(a.KnownPos(i, j), b.KnownPos(i, j)) << where << " " << i << " of " << j;
    }
  }
}

struct Flown {
  int steps = 0, retired = 0, predicted = 0;
};

// Flies `episodes` episodes of greedy moves (with a random move now and then, so that UAVs
// meet and part) in an incremental and a whole-map environment; counts what it compared.
Flown FlyBoth(const ScenarioConfig& cfg, int episodes, bool retire_and_predict) {
  const auto w = World::Make(cfg);
  Env inc(w), full(w);
  inc.SetMergeMode(MergeMode::kLogged);  // these grids are small: kAuto would merge whole maps
  full.SetMergeMode(MergeMode::kFull);
  planners::GreedyPolicy greedy;
  Rng rng(7);
  Flown flown;
  for (int k = 0; k < episodes; ++k) {
    const uint64_t seed = planners::EpisodeSeed(21, k);
    inc.Reset(seed);
    full.Reset(seed);
    if (k % 2 == 1) {  // mid-mission: some cells covered before the first step
      const std::vector<int> cells = {0, 1, w->cols() + 2};
      inc.PreCover(cells);
      full.PreCover(cells);
    }
    greedy.BeginEpisode(inc, planners::PolicySeed(seed));
    ExpectSameKnowledge(inc, full, "episode " + std::to_string(k) + " start");
    while (!inc.done()) {
      for (int i = 0; i < inc.num_uavs(); ++i) {
        if (!inc.alive(i)) continue;
        Move m = greedy.Act(inc, i);
        if (rng.Uniform() < 0.2) {
          const uint8_t legal = inc.LegalMask(i);
          for (int t = 0; t < 4; ++t) {
            const int c = static_cast<int>(rng.UniformInt(4));
            if (legal & (1u << c)) {
              m = static_cast<Move>(c);
              break;
            }
          }
        }
        inc.Choose(i, m);
        full.Choose(i, m);
      }
      if (retire_and_predict && inc.step() % 7 == 3) {
        for (int i = 0; i < inc.num_uavs(); ++i) {
          if (inc.alive(i) && !inc.UgvHears(i) && inc.UgvBelievedPos(i).Valid()) {
            inc.Predict(i, inc.UgvBelievedPos(i));
            full.Predict(i, full.UgvBelievedPos(i));
            ++flown.predicted;
            break;
          }
        }
      }
      inc.Step();
      full.Step();
      greedy.EndStep(inc);
      ++flown.steps;
      if (retire_and_predict && inc.step() > 10 && inc.num_alive() > 1 && inc.alive(1) &&
          !inc.retired(1) && inc.AtUgv(inc.pos(1))) {
        inc.Retire(1);
        full.Retire(1);
        ++flown.retired;
      }
      ExpectSameKnowledge(inc, full,
                          "episode " + std::to_string(k) + " step " + std::to_string(inc.step()));
      if (::testing::Test::HasFatalFailure()) return flown;
    }
  }
  return flown;
}

TEST(IncrementalMerge, EqualsWholeMapMergesThroughCommLossAndFailures) {
  ScenarioConfig cfg = testutil::SquareGrid(12, 5, 3000);
  cfg.map.obstacles = 8;
  cfg.faults.random_comm_loss_rate = 0.15;
  cfg.faults.random_comm_loss_min_steps = 1;
  cfg.faults.random_comm_loss_max_steps = 12;
  cfg.faults.random_failure_rate = 0.004;
  EXPECT_GT(FlyBoth(cfg, 8, false).steps, 400);
}

TEST(IncrementalMerge, EqualsWholeMapMergesWithPeerGroupsAndAUgvOutOfRange) {
  ScenarioConfig cfg = testutil::SquareGrid(14, 6, 3000);
  cfg.map.obstacles = 10;
  cfg.comms.ugv_range_m = 1400;  // 7 cells
  cfg.comms.peer_range_m = 600;  // 3 cells
  cfg.comms.ugv_cell = {0, 0};
  cfg.faults.random_comm_loss_rate = 0.05;
  EXPECT_GT(FlyBoth(cfg, 6, false).steps, 300);
}

TEST(IncrementalMerge, EqualsWholeMapMergesThroughReturnsAndPredictions) {
  ScenarioConfig cfg = testutil::SquareGrid(10, 4, 3000);
  cfg.map.obstacles = 5;
  cfg.faults.random_comm_loss_rate = 0.2;
  cfg.faults.random_comm_loss_max_steps = 8;
  const Flown f = FlyBoth(cfg, 8, true);
  EXPECT_GT(f.steps, 200);
  EXPECT_GT(f.retired, 0);
  EXPECT_GT(f.predicted, 0);
}

}  // namespace
}  // namespace sert::world
