// PresetRunConfig: a scenario preset with a learner preset filled in under it.
#include "sert/train/run_config.h"

#include <gtest/gtest.h>

#include "sert/core/error.h"

namespace sert::train {
namespace {

TEST(PresetRunConfig, ScenarioPresetWithTheLearnerPresetsKeys) {
  const RunConfig paper = PresetRunConfig("paper-small", "paper");
  const RunConfig tuned = PresetRunConfig("paper-small", "tuned");
  // The scenario is paper-small's (5 × 5 cells of 200 m, 2 UAVs, 1 random obstacle) in both.
  for (const RunConfig* c : {&paper, &tuned}) {
    EXPECT_EQ(c->scenario.area.width_m, 1000);
    EXPECT_EQ(c->scenario.area.cell_m, 200);
    EXPECT_EQ(c->scenario.fleet.uavs, 2);
    EXPECT_EQ(c->scenario.map.obstacles, 1);
  }
  // paper keeps the defaults; tuned sets its keys over them and leaves the others alone.
  EXPECT_EQ(paper.learner.observation, "absolute");
  EXPECT_EQ(paper.learner.target_update_interval, 50);
  EXPECT_FALSE(paper.learner.double_q);
  EXPECT_EQ(tuned.learner.observation, "egocentric");
  EXPECT_EQ(tuned.learner.lambda_value, "per_uav");
  EXPECT_EQ(tuned.learner.epsilon_steps, 20000);
  EXPECT_EQ(tuned.learner.target_update_interval, 1);
  EXPECT_FLOAT_EQ(static_cast<float>(tuned.learner.tau), 0.005f);
  EXPECT_TRUE(tuned.learner.double_q);
  EXPECT_EQ(tuned.learner.batch_size, paper.learner.batch_size);
  EXPECT_EQ(tuned.train.episodes, paper.train.episodes);
}

TEST(PresetRunConfig, UnknownNamesAreInputErrors) {
  EXPECT_THROW(PresetRunConfig("paper-tiny", "tuned"), InputError);
  EXPECT_THROW(PresetRunConfig("paper-small", "fast"), InputError);
}

}  // namespace
}  // namespace sert::train
