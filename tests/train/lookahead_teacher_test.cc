// The lookahead teacher of approximate policy iteration (train/demonstrations.h MakeTeacher,
// learner.demonstrations = "lookahead"): built from a trained run, it labels every UAV-step
// with the margin costs of its lookahead, and a run that is not a trained one is refused in
// one line naming learner.teacher_run.
#include <gtest/gtest.h>

#include <string>

#include "common/test_helpers.h"
#include "sert/planners/rollout.h"
#include "sert/train/demonstrations.h"
#include "sert/world/env.h"
#include "sert/world/presets.h"
#include "sert/world/world.h"

namespace sert::train {
namespace {

agents::LearnerConfig TeacherConfig(const std::string& run) {
  agents::LearnerConfig c;
  c.demonstrations = "lookahead";
  c.teacher_run = run;
  return c;
}

TEST(LookaheadTeacher, LabelsEveryStepWithItsMovesCosts) {
  const auto world = world::World::Make(world::PresetScenario("paper-small"));
  auto teacher =
      MakeTeacher("lookahead", TeacherConfig(SERT_SOURCE_DIR "/models/paper-small"), *world);
  world::Env env(world);
  int labelled = 0, steps = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = planners::EpisodeSeed(11, k);
    env.Reset(seed);
    teacher->BeginEpisode(env, planners::PolicySeed(seed));
    while (!env.done()) {
      for (int i = 0; i < env.num_uavs(); ++i) {
        world::Move move{};
        ASSERT_TRUE(TeacherMove(*teacher, env, i, move));
        std::array<int, world::kNumMoves> extra{};
        if (TeacherExtraSteps(*teacher, i, move, extra)) {
          ++labelled;
          EXPECT_EQ(extra[static_cast<size_t>(move)], 0);  // the label finishes soonest
        }
        ++steps;
        env.Choose(i, move);
      }
      env.Step();
      teacher->EndStep(env);
    }
    EXPECT_TRUE(env.success());
  }
  EXPECT_EQ(labelled, steps);
}

TEST(LookaheadTeacher, ARunThatIsNotTrainedIsRefusedNamingTheKey) {
  const auto world = world::World::Make(world::PresetScenario("paper-small"));
  const std::string error = testutil::ErrorOf(
      [&] { (void)MakeTeacher("lookahead", TeacherConfig("no/such/run"), *world); });
  EXPECT_NE(error.find("learner.teacher_run = \"no/such/run\""), std::string::npos) << error;
  EXPECT_NE(error.find("not a run directory"), std::string::npos) << error;
  // Any other name is the planner of that name.
  EXPECT_EQ(MakeTeacher("rollout", agents::LearnerConfig{}, *world)->Name(), "rollout");
}

}  // namespace
}  // namespace sert::train
