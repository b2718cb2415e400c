// What an observer sees of the other UAVs (world/others_view.h; DESIGN.md §3, paper §3.2.1,
// §4.5.2) and the one legal-move mask (world/moves_and_collisions.h; DESIGN.md §2 "Moves").
#include "sert/world/others_view.h"

#include <gtest/gtest.h>

#include "sert/world/moves_and_collisions.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

TEST(OthersView, HeardUavsShowTheirTargetsAndWhereTheyStand) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  Env env = MakeEnv(cfg);
  env.Choose(0, kR);
  EXPECT_EQ(SeenPos(env, Observer::kHeard, 1, 0), P(0, 0));
  EXPECT_EQ(SeenTarget(env, Observer::kHeard, 1, 0), P(0, 1));
  // Only earlier UAVs' targets, and never the UAV itself.
  EXPECT_FALSE(SeenTarget(env, Observer::kHeard, 0, 1).Valid());
  EXPECT_FALSE(SeenPos(env, Observer::kHeard, 1, 1).Valid());
  LocalScratch scratch;
  LocalView v;
  SeeOthers(env, Observer::kHeard, 1, scratch, v);
  ASSERT_EQ(v.num_others, 1);
  ASSERT_EQ(v.num_targets, 1);
  EXPECT_EQ(v.targets[0], P(0, 1));
  ASSERT_NE(v.target_from, nullptr);
  EXPECT_EQ(v.target_from[0], P(0, 0));
}

TEST(OthersView, ALostUavHearsNoTargetAndTheUgvShadowSkipsTheSwapCheck) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.comm_loss.push_back({.uav = 0, .start_step = 0, .end_step = 5});
  Env env = MakeEnv(cfg);
  env.Choose(0, kR);
  EXPECT_FALSE(SeenTarget(env, Observer::kHeard, 1, 0).Valid());
  EXPECT_FALSE(SeenPos(env, Observer::kHeard, 1, 0).Valid());  // never heard of UAV 0
  // The UGV does not hear UAV 0 either; it believes nothing of it yet.
  EXPECT_FALSE(SeenTarget(env, Observer::kUgvShadow, 1, 0).Valid());
  EXPECT_FALSE(SeenPos(env, Observer::kUgvShadow, 1, 0).Valid());
  EXPECT_EQ(SeenPos(env, Observer::kUgvShadow, 0, 1), P(0, 3));
  LocalScratch scratch;
  LocalView v;
  SeeOthers(env, Observer::kUgvShadow, 0, scratch, v);
  EXPECT_EQ(v.num_others, 1);
  EXPECT_EQ(v.target_from, nullptr);
}

TEST(OthersView, SensingSeesOnlyWithinTheRadius) {
  ScenarioConfig cfg = AsciiScenario(".....\n", {{0, 0}, {0, 1}, {0, 4}});
  cfg.fleet.sense_radius = 1;
  Env env = MakeEnv(cfg);
  env.Choose(0, kR);
  EXPECT_EQ(SeenPos(env, Observer::kSensed, 1, 0), P(0, 0));
  EXPECT_FALSE(SeenPos(env, Observer::kSensed, 1, 2).Valid());  // 3 cells away
  EXPECT_FALSE(SeenPos(env, Observer::kSensed, 2, 0).Valid());
  EXPECT_EQ(SeenTarget(env, Observer::kSensed, 1, 0), P(0, 1));
  EXPECT_FALSE(SeenTarget(env, Observer::kSensed, 2, 0).Valid());
}

TEST(LegalMoves, OffGridAlwaysKnownObstaclesWhenMaskedNeverAll) {
  // 2 x 2 CDM: [0,1] a known obstacle.
  const uint8_t cdm[4] = {kCov, kObs, kFree, kFree};
  EXPECT_EQ(LegalMoves(2, 2, P(0, 0), cdm, false), kBitDown | kBitRight);
  EXPECT_EQ(LegalMoves(2, 2, P(0, 0), cdm, true), kBitDown);
  // Boxed in by known obstacles: the in-grid moves stay legal (the UAV hovers).
  const uint8_t boxed[4] = {kCov, kObs, kObs, kFree};
  EXPECT_EQ(LegalMoves(2, 2, P(0, 0), boxed, true), kBitDown | kBitRight);
}

}  // namespace
}  // namespace sert::world
