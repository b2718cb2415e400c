// Fleets beyond a shared network's slots (agents/primary_networks.h): one network per UAV
// builds and acts for 12 UAVs with every algorithm's primary networks; a shared network, whose
// UAV one-hot has kSharedNetworkSlots slots, is refused beyond them in one line that names the
// fleet and the way out; without the one-hot (learner.uav_id_input = false) a shared network
// flies any fleet, and a model of one fleet size flies another, each UAV valued by the one
// network on its own view. A learner built for acting (LearnerUse::kAct) has no mixer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "agents_test_util.h"
#include "sert/agents/learner.h"
#include "sert/agents/primary_networks.h"
#include "sert/core/error.h"
#include "sert/world/observation.h"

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

TEST(LargeFleet, ASharedNetworkWithoutTheUavIndexFliesAnyFleet) {
  LearnerConfig cfg = testing::TinyConfig("sert-dqn");
  cfg.shared_network = true;
  cfg.uav_id_input = false;
  cfg.observation = "window";
  cfg.window_radius = 2;
  cfg.coarse_radius = 1;
  const auto two = testing::MakeTestWorld(6, 6, 2);
  const auto trained = MakeLearner(cfg, testing::TinyReplay(), *two, 3, 1);
  testing::TempDir dir;
  const std::string model = dir.Sub("model.safetensors");
  trained->SaveModel(model, {});

  const auto many = testing::MakeTestWorld(9, 9, 40);
  const auto flown = MakeLearner(cfg, testing::TinyReplay(), *many, 11, 1, LearnerUse::kAct);
  flown->LoadModel(model);
  EXPECT_FALSE(flown->MixerTrained());
  world::Env env(many);
  env.Reset(5);
  world::LocalScratch scratch;
  for (int i = 0; i < 40; ++i) {
    // The same network on the same view, whichever UAV it is and whichever learner holds it.
    const auto view = world::MakeLocalView(env, i, world::ObsKind::kLocal, scratch, cfg.Frame());
    std::array<float, 4> a{}, b{};
    const int net = i, net0 = 0;
    flown->ViewValues(std::span<const int>(&net, 1), std::span<const world::LocalView>(&view, 1),
                      nullptr, std::span<std::array<float, 4>>(&a, 1), {});
    trained->ViewValues(std::span<const int>(&net0, 1),
                        std::span<const world::LocalView>(&view, 1), nullptr,
                        std::span<std::array<float, 4>>(&b, 1), {});
    EXPECT_EQ(a, b) << "UAV " << i;
  }

  // A file with the index does not load into a learner without it, and the other way round.
  LearnerConfig with_id = cfg;
  with_id.uav_id_input = true;
  const std::string model_id = dir.Sub("with-id.safetensors");
  MakeLearner(with_id, testing::TinyReplay(), *two, 3, 1)->SaveModel(model_id, {});
  try {
    MakeLearner(cfg, testing::TinyReplay(), *two, 3, 1)->LoadModel(model_id);
    FAIL() << "a model with the UAV index loaded without it";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(model_id));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("learner.uav_id_input = false"));
  }
  EXPECT_THROW(MakeLearner(with_id, testing::TinyReplay(), *two, 3, 1)->LoadModel(model),
               InputError);
}

}  // namespace
}  // namespace sert::agents
