// PresetRunConfig: a scenario preset with a learner preset filled in under it.
#include "sert/train/run_config.h"

#include <gtest/gtest.h>

#include "sert/agents/learner_presets.h"
#include "sert/core/error.h"
#include "sert/world/presets.h"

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

TEST(PresetRunConfig, StrongIsTheExperimentsDefaultLearnerWithoutDemonstrations) {
  // sert experiment run's default; sert train's is strong-average, strong for qmix and vdn.
  EXPECT_EQ(agents::kDefaultLearnerPreset, "strong");
  EXPECT_EQ(agents::DefaultTrainLearnerPreset("sert-dqn"), "strong-average");
  EXPECT_EQ(agents::DefaultTrainLearnerPreset("madqn"), "strong-average");
  EXPECT_EQ(agents::DefaultTrainLearnerPreset("qmix"), "strong");
  EXPECT_EQ(agents::DefaultTrainLearnerPreset("vdn"), "strong");
  const RunConfig strong = PresetRunConfig("paper-small", "strong");
  EXPECT_EQ(strong.learner.observation, "window");
  EXPECT_TRUE(strong.learner.shared_network);
  EXPECT_EQ(strong.learner.n_step, 5);
  EXPECT_TRUE(strong.learner.safe_moves);
  EXPECT_TRUE(strong.learner.double_q);
  EXPECT_EQ(strong.learner.lambda_value, "per_uav");
  // Demonstrations stay an option (README "Learning": they cost rare greedy-policy loops).
  EXPECT_EQ(strong.learner.demonstrations, "none");
  EXPECT_EQ(strong.learner.pretrain_steps, 0);
}

TEST(PresetRunConfig, UnknownNamesAreInputErrors) {
  EXPECT_THROW(PresetRunConfig("paper-tiny", "tuned"), InputError);
  EXPECT_THROW(PresetRunConfig("paper-small", "fast"), InputError);
}

}  // namespace
}  // namespace sert::train

namespace sert::train {
namespace {

// RunConfig::Validate runs when the config is read: a combination that cannot work is one
// InputError naming its keys.
std::string ReadError(const std::string& learner, const std::string& replay = "") {
  toml::table t = config::ParseToml(world::FindPreset("paper-small"), "preset paper-small");
  config::MergeInto(t,
                    config::ParseToml("[learner]\n" + learner + "\n[replay]\n" + replay, "test"));
  try {
    config::Read<RunConfig>(t, "run.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunConfigValidate, RefusesCombinationsThatCannotWorkNamingTheKeys) {
  EXPECT_EQ(ReadError("shared_network = true\nn_step = 3\nobservation = \"window\""), "");
  EXPECT_EQ(ReadError("demonstrations = \"greedy\"\npretrain_steps = 10"), "");
  auto has = [](const std::string& msg, const std::string& what) {
    return msg.find(what) != std::string::npos && msg.rfind("run.toml: ", 0) == 0;
  };
  EXPECT_TRUE(
      has(ReadError("algo = \"qmix\"\ndemonstrations = \"greedy\""), "learner.demonstrations"));
  EXPECT_TRUE(has(ReadError("pretrain_steps = 5"), "learner.pretrain_steps"));
  EXPECT_EQ(ReadError("demonstrations = \"optimal-online\"\nexpert_mix = 0.5"), "");
  EXPECT_TRUE(has(ReadError("expert_mix = 0.5"), "learner.expert_mix = 0.5 needs one"));
  EXPECT_TRUE(has(ReadError("demonstrations = \"greedy+boustrophedon\"\nexpert_mix = 0.5"),
                  "not \"greedy+boustrophedon\""));
  EXPECT_NE(ReadError("demonstrations = \"greedy\"\nexpert_mix = 1.5"), "");
  EXPECT_EQ(ReadError("demonstrations = \"rollout\"\nexpert_labels = true"), "");
  EXPECT_TRUE(has(ReadError("expert_labels = true"),
                  "learner.expert_labels = true needs one demonstrating planner"));
  EXPECT_TRUE(has(ReadError("demonstrations = \"greedy+boustrophedon\"\nexpert_labels = true"),
                  "not \"greedy+boustrophedon\""));
  EXPECT_TRUE(has(ReadError("demonstrations = \"greedy\"\nexpert_labels = true\nmargin_weight = 0"),
                  "learner.margin_weight must be positive"));
  EXPECT_EQ(
      ReadError("demonstrations = \"rollout\"\nexpert_labels = true\nmargin_costs = \"ties\""), "");
  EXPECT_TRUE(has(ReadError("demonstrations = \"greedy\"\nmargin_costs = \"steps\""),
                  "learner.margin_costs = \"steps\" needs the rollout planner's lookahead: "
                  "learner.demonstrations must be \"rollout\", not \"greedy\""));
  EXPECT_NE(ReadError("demonstrations = \"rollout\"\nmargin_costs = \"all\""), "");
  EXPECT_EQ(
      ReadError("demonstrations = \"rollout\"\nexpert_labels = true\nn_step_cut = \"off_label\""),
      "");
  EXPECT_TRUE(has(ReadError("demonstrations = \"rollout\"\nn_step_cut = \"off_label\""),
                  "learner.n_step_cut = \"off_label\" cuts the n-step returns at moves off the "
                  "planner's labels: learner.expert_labels must be true (it is false)"));
  EXPECT_NE(ReadError("demonstrations = \"rollout\"\nexpert_labels = true\nn_step_cut = \"all\""),
            "");
  EXPECT_EQ(ReadError("intermediate_n_step = 1"), "");
  EXPECT_TRUE(has(ReadError("algo = \"qmix\"\nintermediate_n_step = 3"),
                  "learner.intermediate_n_step = 3 applies to SERT-DQN's intermediate target "
                  "only: learner.algo must be \"sert-dqn\", not \"qmix\""));
  EXPECT_TRUE(has(ReadError("", "sampler = \"shared_uniform\"\nsimilarity_td = \"stored\""),
                  "replay.similarity_td"));
  EXPECT_TRUE(has(ReadError("algo = \"madqn\"", "sampler = \"prioritized\""), "replay.sampler"));
  EXPECT_TRUE(has(ReadError("", "p_similar = 0.9\np_less_similar = 0.2"), "replay.p_similar"));
  EXPECT_EQ(ReadError("policy_average = 0.001"), "");
  EXPECT_TRUE(has(ReadError("policy_average = 1.5"), "learner.policy_average"));
  // Out-of-range and unknown values are the schema's errors.
  EXPECT_NE(ReadError("n_step = 0"), "");
  EXPECT_NE(ReadError("demonstrations = \"oracle\""), "");
}

}  // namespace
}  // namespace sert::train
