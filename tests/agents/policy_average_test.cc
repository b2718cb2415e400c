// learner.policy_average (agents/policy_average.h): the model a run saves is the exponential
// moving average of the online networks' weights, recomputed here by hand from the online
// weights after every training step; at the target networks' rate it is the target networks;
// a checkpoint keeps it, so a resumed run saves the same model; a checkpoint without it is
// refused by name; loading a model (eval, a curriculum's start) restarts it there; and a
// learner without the key saves its online networks, as before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "agents_test_util.h"
#include "sert/agents/learner.h"
#include "sert/core/error.h"
#include "sert/core/safetensors.h"

namespace sert::agents::policy_average_test {
namespace {

using testing::AllAlgos;
using testing::ObsKindOf;
using testing::Playground;
using testing::Slurp;
using testing::TempDir;
using testing::TinyConfig;
using testing::TinyReplay;

std::unique_ptr<Learner> MakeOne(const LearnerConfig& cfg, const world::World& w, uint64_t seed) {
  return MakeLearner(cfg, TinyReplay(), w, seed, 1);
}

class AveragePerAlgo : public ::testing::TestWithParam<std::string> {};

INSTANTIATE_TEST_SUITE_P(Algos, AveragePerAlgo, ::testing::ValuesIn(AllAlgos()),
                         testing::AlgoTestName);

// The tensor a checkpoint keeps beside model tensor `name` ("uav0.uav0.0.weight",
// "mixer.mixer.hyper.0.bias") under `kind` ("target", "average"): "uav0.<kind>.uav0.0.weight".
std::string Beside(const std::string& name, const std::string& kind) {
  const size_t dot = name.find('.');
  return name.substr(0, dot) + "." + kind + name.substr(dot);
}

LearnerConfig Averaging(const std::string& algo, double rate) {
  LearnerConfig cfg = TinyConfig(algo);
  cfg.policy_average = rate;
  return cfg;
}

// Every tensor of the model file at `model`, as floats.
std::map<std::string, std::vector<float>> ModelTensors(const std::string& model) {
  std::map<std::string, std::vector<float>> out;
  for (const auto& [name, t] : ReadSafetensors(model).tensors) out[name] = t.ToF32();
  return out;
}

TEST_P(AveragePerAlgo, TheModelIsTheMovingAverageOfTheOnlineWeights) {
  const double rate = 0.2;
  Playground pg(4, 4, 2, ObsKindOf(GetParam()), 300);
  TempDir dir;
  const auto learner = MakeOne(Averaging(GetParam(), rate), *pg.world, 7);
  const std::string state = dir.Sub("state.safetensors");
  const std::string model = dir.Sub("model.safetensors");
  // The model before any step: the initial weights, the average's start.
  learner->SaveModel(model, {});
  std::map<std::string, std::vector<double>> hand;
  for (const auto& [name, values] : ModelTensors(model))
    hand[name] = std::vector<double>(values.begin(), values.end());
  ASSERT_FALSE(hand.empty());
  std::map<std::string, std::vector<float>> online;
  for (int step = 0; step < 9; ++step) {
    ASSERT_TRUE(learner->TrainStep(pg.store, pg.env).trained);
    learner->SaveState(state);
    const SafetensorsFile file = ReadSafetensors(state);
    for (auto& [name, p] : hand) {
      online[name] = file.tensors.at(name).ToF32();
      for (size_t i = 0; i < p.size(); ++i) p[i] = rate * online[name][i] + (1 - rate) * p[i];
    }
  }
  learner->SaveModel(model, {});
  const auto saved = ModelTensors(model);
  ASSERT_EQ(saved.size(), hand.size());
  double moved = 0;  // how far the average lies from the online weights
  for (const auto& [name, p] : hand) {
    const std::vector<float>& got = saved.at(name);
    ASSERT_EQ(got.size(), p.size()) << name;
    for (size_t i = 0; i < p.size(); ++i) {
      // 9 float updates of a convex blend: each rounds by at most one ulp of |p| <= max |w|.
      EXPECT_NEAR(got[i], p[i], 1e-5 * (1 + std::abs(p[i]))) << name << "[" << i << "]";
      moved = std::max(moved, std::abs(static_cast<double>(got[i]) - online.at(name)[i]));
    }
  }
  EXPECT_GT(moved, 1e-3) << "the average should differ from the online weights after 9 steps";
}

// The model file and the checkpoint of `cfg`'s learner after `steps` training steps.
struct Saved {
  SafetensorsFile model;
  SafetensorsFile checkpoint;
};
Saved TrainAndSave(const LearnerConfig& cfg, int steps) {
  Playground pg(4, 4, 2, ObsKindOf(cfg.algo), 300);
  TempDir dir;
  const auto learner = MakeOne(cfg, *pg.world, 3);
  for (int step = 0; step < steps; ++step) learner->TrainStep(pg.store, pg.env);
  const std::string model = dir.Sub("model.safetensors");
  const std::string state = dir.Sub("state.safetensors");
  learner->SaveModel(model, {});
  learner->SaveState(state);
  return {ReadSafetensors(model), ReadSafetensors(state)};
}

TEST_P(AveragePerAlgo, AtTheTargetRateTheModelIsTheTargetNetworks) {
  LearnerConfig cfg = Averaging(GetParam(), 0.25);
  cfg.tau = 0.25;
  cfg.target_update_interval = 1;
  const Saved saved = TrainAndSave(cfg, 6);
  for (const auto& [name, t] : saved.model.tensors) {
    EXPECT_EQ(t.ToF32(), saved.checkpoint.tensors.at(Beside(name, "target")).ToF32()) << name;
    EXPECT_EQ(t.ToF32(), saved.checkpoint.tensors.at(Beside(name, "average")).ToF32()) << name;
    EXPECT_NE(t.ToF32(), saved.checkpoint.tensors.at(name).ToF32())
        << name << " is the online tensor";
  }
}

TEST_P(AveragePerAlgo, WithoutTheKeyTheModelIsTheOnlineNetworks) {
  const Saved saved = TrainAndSave(TinyConfig(GetParam()), 4);
  for (const auto& [name, t] : saved.model.tensors) {
    EXPECT_EQ(t.ToF32(), saved.checkpoint.tensors.at(name).ToF32()) << name;
    EXPECT_EQ(saved.checkpoint.tensors.count(Beside(name, "average")), 0u) << name;
  }
}

// K steps, save the state, resume in a fresh learner (another seed), K more: the same model
// as 2K steps straight.
TEST_P(AveragePerAlgo, AResumedRunSavesTheSameAverage) {
  const LearnerConfig cfg = Averaging(GetParam(), 0.1);
  Playground pg(4, 4, 2, ObsKindOf(GetParam()), 300);
  TempDir dir;
  const auto straight = MakeOne(cfg, *pg.world, 5);
  for (int k = 0; k < 5; ++k) straight->TrainStep(pg.store, pg.env);
  const std::string mid = dir.Sub("mid.safetensors");
  straight->SaveState(mid);
  for (int k = 0; k < 5; ++k) straight->TrainStep(pg.store, pg.env);
  const std::string want = dir.Sub("straight.safetensors");
  straight->SaveModel(want, {});

  const auto resumed = MakeOne(cfg, *pg.world, 1234);
  resumed->LoadState(mid);
  for (int k = 0; k < 5; ++k) resumed->TrainStep(pg.store, pg.env);
  const std::string got = dir.Sub("resumed.safetensors");
  resumed->SaveModel(got, {});
  EXPECT_TRUE(Slurp(got) == Slurp(want)) << GetParam();
}

TEST_P(AveragePerAlgo, ACheckpointWithoutTheAverageIsRefusedByName) {
  Playground pg(4, 4, 2, ObsKindOf(GetParam()), 300);
  TempDir dir;
  const auto plain = MakeOne(TinyConfig(GetParam()), *pg.world, 5);
  plain->TrainStep(pg.store, pg.env);
  const std::string state = dir.Sub("plain.safetensors");
  plain->SaveState(state);
  const auto averaging = MakeOne(Averaging(GetParam(), 0.1), *pg.world, 5);
  try {
    averaging->LoadState(state);
    ADD_FAILURE() << "a checkpoint without the average was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(state), std::string::npos) << what;
    EXPECT_NE(what.find("learner.policy_average"), std::string::npos) << what;
    EXPECT_NE(what.find("average."), std::string::npos) << what;
  }
}

// A loaded model (sert eval) or a curriculum's start restarts the average at the loaded
// weights, not at the constructor's.
TEST_P(AveragePerAlgo, LoadingAModelRestartsTheAverageThere) {
  Playground pg(4, 4, 2, ObsKindOf(GetParam()), 300);
  TempDir dir;
  const auto trained = MakeOne(TinyConfig(GetParam()), *pg.world, 7);
  for (int k = 0; k < 4; ++k) trained->TrainStep(pg.store, pg.env);
  const std::string model = dir.Sub("model.safetensors");
  trained->SaveModel(model, {});

  const auto loaded = MakeOne(Averaging(GetParam(), 0.1), *pg.world, 99);
  loaded->LoadModel(model);
  const std::string again = dir.Sub("again.safetensors");
  loaded->SaveModel(again, {});
  EXPECT_TRUE(Slurp(again) == Slurp(model)) << GetParam();

  const auto started = MakeOne(Averaging(GetParam(), 0.1), *pg.world, 99);
  started->InitFrom(model);
  started->SaveModel(again, {});
  const auto want = ModelTensors(model);
  for (const auto& [name, values] : ModelTensors(again)) {
    if (name.rfind("mixer.", 0) == 0) continue;  // a curriculum starts the primaries only
    EXPECT_EQ(values, want.at(name)) << name;
  }
}

}  // namespace
}  // namespace sert::agents::policy_average_test
