// Mid-mission starts (train/midmission_start.h; DESIGN.md §4): the draw's bounds and
// determinism, the config keys that keep an unchanged config's TOML and hash, and training
// with them (deterministic, exact on resume, different from mission starts).
#include "sert/train/midmission_start.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/planners/rollout.h"
#include "sert/world/world.h"
#include "train_test_util.h"

namespace sert::train {
namespace {

namespace fs = std::filesystem;
using testing::Quiet;
using testing::Slurp;
using testing::TempDir;
using testing::TinyRun;

TEST(MidMissionStart, DrawsCellsToCoverLeavesOneAndRepeatsForTheSameSeed) {
  RunConfig cfg = TinyRun();
  cfg.train.midmission_rate = 1.0;
  cfg.train.midmission_max_fraction = 0.9;
  world::Env env(world::World::Make(cfg.scenario));
  MidMissionStart draw, again;
  std::set<size_t> sizes;
  for (uint64_t e = 0; e < 200; ++e) {
    const uint64_t seed = planners::EpisodeSeed(3, static_cast<int>(e));
    env.Reset(seed);
    const std::vector<int> cells = draw.Draw(cfg.train, env, seed);
    const int open = env.metrics().cells_to_cover - env.covered_count();
    ASSERT_GE(cells.size(), 1u) << e;
    EXPECT_LE(static_cast<int>(cells.size()), static_cast<int>(0.9 * open)) << e;
    std::set<int> distinct(cells.begin(), cells.end());
    EXPECT_EQ(distinct.size(), cells.size()) << e;
    for (const int c : cells) {
      EXPECT_TRUE(env.NeedsCover(c)) << e;
      EXPECT_FALSE(env.Covered(env.truth().At(c))) << e;
    }
    EXPECT_EQ(again.Draw(cfg.train, env, seed), cells) << e;
    sizes.insert(cells.size());
    env.PreCover(cells);
    EXPECT_FALSE(env.done()) << e;  // at least one cell is left
  }
  EXPECT_GT(sizes.size(), 5u);  // the share varies
}

TEST(MidMissionStart, TheRateIsTheShareOfEpisodesAndZeroDrawsNothing) {
  RunConfig cfg = TinyRun();
  world::Env env(world::World::Make(cfg.scenario));
  MidMissionStart draw;
  int drawn = 0;
  for (int e = 0; e < 400; ++e) {
    const uint64_t seed = planners::EpisodeSeed(5, e);
    env.Reset(seed);
    cfg.train.midmission_rate = 0.0;
    EXPECT_TRUE(draw.Draw(cfg.train, env, seed).empty());
    cfg.train.midmission_rate = 0.25;
    drawn += draw.Draw(cfg.train, env, seed).empty() ? 0 : 1;
  }
  // Binomial(400, 0.25): mean 100, sd 8.7; the bounds are beyond 5 sd.
  EXPECT_GT(drawn, 55);
  EXPECT_LT(drawn, 145);
}

TEST(MidMissionStart, KeysAtTheirDefaultsLeaveTheConfigTextAndHashAsBefore) {
  RunConfig cfg = TinyRun();
  const std::string before = config::ToToml(cfg);
  EXPECT_EQ(before.find("midmission"), std::string::npos);
  cfg.train.midmission_rate = 0.5;
  const std::string text = config::ToToml(cfg);
  EXPECT_NE(text.find("midmission_rate = 0.5"), std::string::npos);
  EXPECT_NE(ConfigHash(cfg), ConfigHash(TinyRun()));
  const RunConfig back = config::Read<RunConfig>(config::ParseToml(text, "test"), "test");
  EXPECT_EQ(back.train.midmission_rate, 0.5);
  EXPECT_EQ(config::ToToml(back), text);
  // Out of range is a config error naming the key.
  toml::table t = config::ParseToml(before, "test");
  config::ApplyOverride(t, "train.midmission_rate=1.5");
  try {
    config::Read<RunConfig>(t, "test");
    FAIL() << "accepted train.midmission_rate = 1.5";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("train.midmission_rate"), std::string::npos) << e.what();
  }
}

TEST(MidMissionStart, TrainingWithItIsDeterministicExactOnResumeAndDiffers) {
  TempDir tmp;
  RunConfig cfg = TinyRun();
  cfg.train.episodes = 6;
  cfg.train.checkpoint_every = 2;
  Train(cfg, "", tmp.Sub("plain"), Quiet());
  cfg.train.midmission_rate = 0.5;
  Train(cfg, "", tmp.Sub("a"), Quiet());
  Train(cfg, "", tmp.Sub("split"), Quiet(3));
  Resume(tmp.Sub("split"), Quiet());
  auto curve = [&](const char* r) { return Slurp(fs::path(tmp.Sub(r)) / "learning_curve.csv"); };
  auto model = [&](const char* r) { return Slurp(fs::path(tmp.Sub(r)) / "model.safetensors"); };
  EXPECT_EQ(curve("split"), curve("a"));
  EXPECT_TRUE(model("split") == model("a"));
  EXPECT_NE(curve("plain"), curve("a"));
  EXPECT_NE(Slurp(fs::path(tmp.Sub("a")) / "config.toml").find("midmission_rate = 0.5"),
            std::string::npos);
}

}  // namespace
}  // namespace sert::train
