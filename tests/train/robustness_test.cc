// Issue 12 at the training layer: every part of a checkpoint is validated when it is read
// (loop state ranges, the curve against the episode count, RNG states, counters, non-finite
// weights, checksums), an edited config.toml is refused on resume, two writers cannot share
// a run directory, a config that cannot fit in memory is refused up front, and a model with
// non-finite weights is not evaluated.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "sert/core/error.h"
#include "sert/core/run_lock.h"
#include "sert/core/safetensors.h"
#include "sert/train/evaluate.h"
#include "sert/train/memory_estimate.h"
#include "sert/train/trainer.h"
#include "sert/world/world.h"
#include "train_test_util.h"

namespace sert::train {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::Slurp;
using testing::TempDir;
using testing::TinyRun;

using testing::Quiet;

std::string ResumeError(const std::string& run) {
  try {
    Resume(run, Quiet());
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

// A run of 6 episodes stopped after 3, its checkpoint at episode 2.
class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Train(TinyRun(), "", run_, Quiet(3));
    ASSERT_TRUE(fs::exists(ckpt() / "loop.json"));
  }
  fs::path ckpt() const { return fs::path(run_) / "checkpoint"; }
  nlohmann::json Loop() const { return nlohmann::json::parse(Slurp(ckpt() / "loop.json")); }
  // Writes loop.json edited, without its own checksum (as a crafted or old file would be).
  void WriteLoop(nlohmann::json j) const {
    j.erase("checksum");
    WriteFileAtomic(ckpt() / "loop.json", j.dump());
  }
  // Rewrites the learner state edited; the loop state then names no file checksums.
  template <class F>
  void EditLearner(F&& edit) const {
    SafetensorsFile f = ReadSafetensors(ckpt() / "learner.safetensors");
    edit(f);
    WriteSafetensors(ckpt() / "learner.safetensors", f);
    nlohmann::json j = Loop();
    j.erase("files");
    WriteLoop(j);
  }
  TempDir tmp_;
  std::string run_ = tmp_.Sub("run");
};

TEST_F(CheckpointTest, LoopStateOutOfRangeIsRefused) {
  const nlohmann::json good = Loop();
  struct Case {
    const char* key;
    nlohmann::json value;
    const char* expected;
  };
  const Case cases[] = {
      {"episode", -1, "episode = -1 is not an integer in [1, 6]"},
      {"episode", 7, "episode = 7 is not an integer in [1, 6]"},
      {"episode", 5, "recent_success must list the last 5 episodes"},
      {"env_steps", -3, "env_steps = -3"},
      {"env_steps", 1000000, "env_steps = 1000000"},
      {"act_rng", nlohmann::json::array({0, 0, 0, 0}), "all-zero RNG state"},
      {"wall_s", -1.0, "wall_s is not a finite number"},
      {"recent_success", nlohmann::json::array({1, 2}), "holds 2, expected 0 or 1"},
      {"surprise", 1, "unknown key 'surprise'"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = good;
    j[c.key] = c.value;
    WriteLoop(j);
    EXPECT_THAT(ResumeError(run_), HasSubstr(c.expected)) << c.key;
  }
}

TEST_F(CheckpointTest, ACurveCutShortOrWithExtraLinesIsRefused) {
  const nlohmann::json good = Loop();
  const std::string curve = good["curve"];
  nlohmann::json j = good;
  j["curve"] = curve.substr(0, curve.rfind('\n', curve.size() - 2) + 1);  // last row dropped
  WriteLoop(j);
  EXPECT_THAT(ResumeError(run_), HasSubstr("cut short"));
  j["curve"] = curve + "2" + curve.substr(curve.rfind('\n', curve.size() - 2) + 2);
  WriteLoop(j);
  EXPECT_THAT(ResumeError(run_), HasSubstr("extra or missing lines"));
  j["curve"] = curve.substr(0, curve.size() - 1);  // no final newline
  WriteLoop(j);
  EXPECT_THAT(ResumeError(run_), HasSubstr("ends inside line"));
}

TEST_F(CheckpointTest, AnEditedLoopStateFailsItsChecksum) {
  std::string text = Slurp(ckpt() / "loop.json");
  const size_t at = text.find("\"wall_s\":");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "1");
  WriteFileAtomic(ckpt() / "loop.json", text);
  EXPECT_THAT(ResumeError(run_), HasSubstr("fails its checksum"));
}

TEST_F(CheckpointTest, AFlippedBitInTheLearnerStateOrReplayIsFound) {
  for (const char* name : {"learner.safetensors", "replay.bin"}) {
    const fs::path file = ckpt() / name;
    const std::string bytes = Slurp(file);
    std::string flipped = bytes;
    flipped[flipped.size() - 5] ^= 0x10;
    WriteFileAtomic(file, flipped);
    EXPECT_THAT(ResumeError(run_), HasSubstr("fails its checksum")) << name;
    WriteFileAtomic(file, bytes);
  }
}

TEST_F(CheckpointTest, LearnerMetadataIsValidatedNotParsedBlindly) {
  const SafetensorsFile good = ReadSafetensors(ckpt() / "learner.safetensors");
  const struct {
    const char* key;
    const char* value;
    const char* expected;
  } cases[] = {
      {"train_steps", "abc", "metadata train_steps = 'abc' is not an integer"},
      {"train_steps", "-5", "metadata train_steps = '-5'"},
      {"uav0.adam.step", "-1", "metadata uav0.adam.step = '-1'"},
      {"int_rng", "0000000000000000000000000000000000000000000000000000000000000000",
       "metadata int_rng is the all-zero RNG state"},
      {"uav1.rng", "0000000000000000000000000000000000000000000000000000000000000000",
       "all-zero RNG state"},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(good.metadata.contains(c.key)) << c.key;
    EditLearner([&](SafetensorsFile& f) {
      f = good;
      f.metadata[c.key] = c.value;
    });
    EXPECT_THAT(ResumeError(run_), HasSubstr(c.expected)) << c.key;
  }
}

TEST_F(CheckpointTest, ANonFiniteWeightIsNeverResumedAsTheLastGoodCheckpoint) {
  EditLearner([](SafetensorsFile& f) {
    auto& t = f.tensors.at("uav0.target.uav0.0.weight");
    std::vector<float> v = t.ToF32();
    v[3] = std::numeric_limits<float>::quiet_NaN();
    t = SafetensorsTensor::FromF32(t.shape, v);
  });
  EXPECT_THAT(ResumeError(run_),
              HasSubstr("tensor 'uav0.target.uav0.0.weight' holds nan at index 3"));
}

TEST_F(CheckpointTest, AnEditedConfigIsRefusedOnResume) {
  const fs::path config = fs::path(run_) / "config.toml";
  std::string text = Slurp(config);
  const size_t at = text.find("episodes = 6");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 12, "episodes = 9");
  WriteFileAtomic(config, text);
  EXPECT_THAT(ResumeError(run_), HasSubstr("config.toml was edited after the run started"));
}

TEST_F(CheckpointTest, TwoWritersCannotShareARunDirectory) {
  const FolderLock other(run_, "--out");  // as another process would hold it
  EXPECT_THAT(ResumeError(run_), HasSubstr("is in use by another sert process"));
  try {
    Train(TinyRun(), "", run_, Quiet());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is in use"));
  }
}

TEST(MemoryEstimate, SizesInsideTheirRangesThatCannotFitAreRefusedUpFront) {
  const double limit = 16.0 * 1024 * 1024 * 1024;  // a 16 GiB machine, on any test host
  RunConfig cfg = TinyRun();
  const auto world = world::World::Make(cfg.scenario);
  EXPECT_NO_THROW(CheckMemoryFits(cfg, *world, true, limit));
  const RunConfig paper = PresetRunConfig("paper-large", "tuned");
  EXPECT_NO_THROW(CheckMemoryFits(paper, *world::World::Make(paper.scenario), true, limit));
  auto refused = [&](RunConfig c, const char* key) {
    try {
      CheckMemoryFits(c, *world::World::Make(c.scenario), true, limit);
      ADD_FAILURE() << "not refused: " << key;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(key));
      EXPECT_THAT(e.what(), HasSubstr("of memory and the machine has 16.0 GiB"));
    }
  };
  RunConfig hidden = TinyRun();
  hidden.learner.hidden = {65536, 65536};
  refused(hidden, "learner.hidden = [65536, 65536]");
  RunConfig replay = TinyRun();
  replay.replay.capacity = 1'000'000'000;
  refused(replay, "replay.capacity = 1000000000");
  EXPECT_GT(MachineMemoryBytes(), 0.0);
}

TEST(MemoryEstimate, ALearnerForActingOnAnotherSizeLeavesTheMixerOut) {
  // A window model of 15 x 15 flown on a 220 x 220 grid with 32 UAVs: the mixer, whose input is
  // the whole grid, is most of the estimate; built for acting, the learner has none.
  RunConfig cfg = PresetRunConfig("paper-large", "dqfd-rollout");
  cfg.scenario.area.width_m = cfg.scenario.area.height_m = 220 * cfg.scenario.area.cell_m;
  cfg.scenario.fleet.uavs = 32;
  cfg.learner.uav_id_input = false;
  const auto world = world::World::Make(cfg.scenario);
  const MemoryEstimate train = EstimateMemory(cfg, *world, false);
  const MemoryEstimate act = EstimateMemory(cfg, *world, false, /*with_mixer=*/false);
  EXPECT_GT(train.total(), 16.0 * 1024 * 1024 * 1024);
  EXPECT_LT(act.total(), train.total() / 50);
  const double limit = 16.0 * 1024 * 1024 * 1024;
  EXPECT_THROW(CheckMemoryFits(cfg, *world, false, limit), InputError);
  EXPECT_NO_THROW(CheckMemoryFits(cfg, *world, false, limit, /*with_mixer=*/false));
}

TEST(EvaluateModel, AModelWithNonFiniteWeightsIsRefused) {
  TempDir tmp;
  RunConfig cfg = TinyRun("madqn");
  cfg.train.episodes = 2;
  const std::string run = tmp.Sub("run");
  Train(cfg, "", run, Quiet());
  const auto world = world::World::Make(cfg.scenario);
  EXPECT_NO_THROW(LoadTrainedLearner(run, ReadRunConfig(run), *world));
  const fs::path model = fs::path(run) / "model.safetensors";
  SafetensorsFile f = ReadSafetensors(model);
  for (auto& [name, t] : f.tensors) {
    std::vector<float> v(static_cast<size_t>(t.NumElements()),
                         std::numeric_limits<float>::quiet_NaN());
    t = SafetensorsTensor::FromF32(t.shape, v);
  }
  WriteSafetensors(model, f);
  try {
    LoadTrainedLearner(run, ReadRunConfig(run), *world);
    ADD_FAILURE() << "an all-NaN model was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds nan"));
  }
}

}  // namespace
}  // namespace sert::train
