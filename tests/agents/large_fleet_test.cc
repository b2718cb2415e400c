// Fleets beyond a shared network's slots (agents/primary_networks.h): one network per UAV
// builds and acts for 12 UAVs with every algorithm's primary networks; a shared network, whose
// UAV one-hot has kSharedNetworkSlots slots, is refused beyond them in one line that names the
// fleet and the way out.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "agents_test_util.h"
#include "sert/agents/learner.h"
#include "sert/agents/primary_networks.h"
#include "sert/core/error.h"

namespace sert::agents {
namespace {

TEST(LargeFleet, PerUavNetworksFlyTwelveUavs) {
  const auto w = testing::MakeTestWorld(8, 8, 12);
  for (const char* algo : {"sert-dqn", "madqn", "vdn"}) {
    LearnerConfig cfg = testing::TinyConfig(algo);
    cfg.shared_network = false;
    const auto learner = MakeLearner(cfg, testing::TinyReplay(), *w, 3, 1);
    EXPECT_EQ(learner->num_uavs(), 12) << algo;
    world::Env env(w);
    env.Reset(5);
    Rng rng(1);
    for (int i = 0; i < 12; ++i) {
      std::array<float, 4> q{};
      learner->QValues(env, i, q);
      for (float v : q) EXPECT_TRUE(std::isfinite(v)) << algo;
      const world::Move m = learner->Act(env, i, 0.0, rng);
      EXPECT_NE(env.LegalMask(i) >> static_cast<int>(m) & 1, 0) << algo << " UAV " << i;
    }
  }
}

TEST(LargeFleet, ASharedNetworkFliesAtMostItsSlots) {
  LearnerConfig cfg = testing::TinyConfig("sert-dqn");
  cfg.shared_network = true;
  const auto at_slots = testing::MakeTestWorld(6, 6, kSharedNetworkSlots);
  EXPECT_NO_THROW(MakeLearner(cfg, testing::TinyReplay(), *at_slots, 3, 1));
  const auto beyond = testing::MakeTestWorld(6, 6, kSharedNetworkSlots + 1);
  try {
    MakeLearner(cfg, testing::TinyReplay(), *beyond, 3, 1);
    FAIL() << "a shared network built for " << kSharedNetworkSlots + 1 << " UAVs";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("fleet.uavs = 9"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("learner.shared_network = false"));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace sert::agents
