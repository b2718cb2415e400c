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

TEST(PresetRunConfig, DqnWindowIsTheDefaultLearnerWithoutItsTeacher) {
  // One default for sert train and sert experiment run, every algorithm.
  EXPECT_EQ(agents::kDefaultLearnerPreset, "dqfd-rollout");
  EXPECT_TRUE(agents::PresetUsesDemonstrations("dqfd-rollout"));
  EXPECT_FALSE(agents::PresetUsesDemonstrations("dqn-window"));
  EXPECT_FALSE(agents::PresetUsesDemonstrations("paper"));
  const RunConfig strong = PresetRunConfig("paper-small", "dqn-window");
  EXPECT_EQ(config::ToToml(strong), config::ToToml(PresetRunConfig("paper-small", "strong")));
  EXPECT_EQ(strong.learner.observation, "window");
  EXPECT_TRUE(strong.learner.shared_network);
  EXPECT_EQ(strong.learner.n_step, 5);
  EXPECT_TRUE(strong.learner.safe_moves);
  EXPECT_TRUE(strong.learner.double_q);
  EXPECT_EQ(strong.learner.lambda_value, "per_uav");
  EXPECT_EQ(strong.learner.demonstrations, "none");
  EXPECT_EQ(strong.learner.pretrain_steps, 0);
  EXPECT_EQ(strong.learner.policy_average, 0.0);
  // dqfd-rollout is dqn-window plus its teacher; strong-average is its older name.
  const RunConfig average = PresetRunConfig("paper-small", "dqfd-rollout");
  EXPECT_EQ(config::ToToml(average),
            config::ToToml(PresetRunConfig("paper-small", "strong-average")));
  EXPECT_EQ(average.learner.demonstrations, "rollout");
  EXPECT_TRUE(average.learner.expert_labels);
  EXPECT_EQ(average.learner.margin_costs, "ties");
  EXPECT_EQ(average.learner.demo_episodes, 3000);
  EXPECT_DOUBLE_EQ(average.learner.policy_average, 0.005);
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
// InputError naming its keys. The error of paper-small with `text` (TOML tables) merged over
// it, or "" when it reads.
std::string ReadTomlError(const std::string& text) {
  toml::table t = config::ParseToml(world::FindPreset("paper-small"), "preset paper-small");
  config::MergeInto(t, config::ParseToml(text, "test"));
  try {
    config::Read<RunConfig>(t, "run.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string ReadError(const std::string& learner, const std::string& replay = "") {
  return ReadTomlError("[learner]\n" + learner + "\n[replay]\n" + replay);
}

TEST(RunConfigValidate, RefusesCombinationsThatCannotWorkNamingTheKeys) {
  EXPECT_EQ(ReadError("shared_network = true\nn_step = 3\nobservation = \"window\""), "");
  EXPECT_EQ(ReadError("demonstrations = \"greedy\"\npretrain_steps = 10"), "");
  auto has = [](const std::string& msg, const std::string& what) {
    return msg.find(what) != std::string::npos && msg.rfind("run.toml: ", 0) == 0;
  };
  // QMIX and VDN take demonstrations: the margin acts on each UAV's utility.
  EXPECT_EQ(ReadError("algo = \"qmix\"\ndemonstrations = \"greedy\""), "");
  EXPECT_EQ(ReadError("algo = \"vdn\"\ndemonstrations = \"rollout\"\nexpert_labels = true"), "");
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
                  "learner.demonstrations must be \"rollout\", \"rollout-latency\" or "
                  "\"lookahead\", not \"greedy\""));
  // Only a shared network can leave the UAV index out.
  EXPECT_EQ(ReadError("shared_network = true\nuav_id_input = false"), "");
  EXPECT_TRUE(has(ReadError("shared_network = false\nuav_id_input = false"),
                  "learner.uav_id_input = false applies to one network shared by the UAVs"));
  // The idle input is a scalar of the window observation.
  EXPECT_EQ(ReadError("observation = \"window\"\nidle_input = true"), "");
  EXPECT_TRUE(has(ReadError("idle_input = true"),
                  "learner.idle_input = true is a scalar of the window observation: "
                  "learner.observation must be \"window\" (it is \"absolute\")"));
  EXPECT_EQ(ReadError("observation = \"window\"\nmove_prior = 0.5"), "");
  EXPECT_TRUE(has(ReadError("move_prior = 0.5"),
                  "learner.move_prior = 0.5 adds the window observation's move scalars"));
  EXPECT_NE(ReadError("observation = \"window\"\nmove_prior = -1"), "");
  // The summary state is a mixer's input: MADQN and VDN have no mixer reading it.
  EXPECT_EQ(ReadError("mixer_state = \"summary\"\nstate_blocks = 6"), "");
  EXPECT_EQ(ReadError("algo = \"qmix\"\nmixer_state = \"summary\""), "");
  EXPECT_TRUE(has(ReadError("algo = \"madqn\"\nmixer_state = \"summary\""),
                  "learner.mixer_state = \"summary\" is the input of a mixer network: "
                  "learner.algo \"madqn\" has none"));
  EXPECT_TRUE(has(ReadError("algo = \"vdn\"\nmixer_state = \"summary\""), "\"vdn\" has none"));
  EXPECT_TRUE(has(ReadError("state_blocks = 6"),
                  "learner.state_blocks = 6 applies to learner.mixer_state = \"summary\""));
  // Per-UAV weights belong to SERT-DQN's mixer over the summary.
  EXPECT_EQ(ReadError("mixer_state = \"summary\"\nmixer_per_uav = true"), "");
  EXPECT_TRUE(has(ReadError("mixer_per_uav = true"),
                  "learner.mixer_per_uav = true weighs the UAVs of SERT-DQN's mixer over the "
                  "summary state: it needs learner.algo = \"sert-dqn\" (it is \"sert-dqn\") "
                  "and learner.mixer_state = \"summary\" (it is \"grid\")"));
  EXPECT_TRUE(has(ReadError("algo = \"qmix\"\nmixer_state = \"summary\"\nmixer_per_uav = true"),
                  "(it is \"qmix\")"));
  EXPECT_NE(ReadError("mixer_state = \"coarse\""), "");
  EXPECT_NE(ReadError("mixer_state = \"summary\"\nstate_blocks = 33"), "");
  // The lookahead teacher names its run, and only it reads one.
  EXPECT_TRUE(has(ReadError("demonstrations = \"lookahead\""), "needs learner.teacher_run"));
  EXPECT_TRUE(has(ReadError("demonstrations = \"rollout\"\nteacher_run = \"models/x\""),
                  "learner.teacher_run = \"models/x\" is read only by learner.demonstrations = "
                  "\"lookahead\" (it is \"rollout\")"));
  EXPECT_EQ(ReadError("demonstrations = \"lookahead\"\nteacher_run = \"models/x\"\n"
                      "expert_labels = true\nmargin_costs = \"ties\""),
            "");
  EXPECT_EQ(ReadError("demonstrations = \"rollout-latency\"\nexpert_labels = true\n"
                      "margin_costs = \"steps\""),
            "");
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

// train.grid_sides needs what does not depend on the grid, and no cell of one grid.
TEST(RunConfigValidate, GridSidesNeedASizeFreeLearner) {
  auto has = [](const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
  };
  const std::string free =
      "[learner]\nobservation = \"window\"\nshared_network = true\nmixer_state = \"summary\"\n";
  EXPECT_EQ(ReadTomlError(free + "[train]\ngrid_sides = [5, 8]\n"), "");
  EXPECT_TRUE(has(ReadTomlError("[train]\ngrid_sides = [5, 8]\n"),
                  "run.toml: train.grid_sides trains on grids of several sizes: "
                  "learner.observation must be \"window\" (it is \"absolute\")"));
  EXPECT_TRUE(has(ReadTomlError("[learner]\nobservation = \"window\"\nshared_network = true\n"
                                "[train]\ngrid_sides = [5, 8]\n"),
                  "learner.mixer_state must be \"summary\" (it is \"grid\")"));
  EXPECT_EQ(ReadTomlError("[learner]\nobservation = \"window\"\nshared_network = true\n"
                          "algo = \"vdn\"\n[train]\ngrid_sides = [5, 8]\n"),
            "");
  EXPECT_TRUE(has(ReadTomlError(free + "[train]\ngrid_sides = [5, 8]\nmidmission_rate = 0.5\n"),
                  "train.midmission_rate must be 0"));
  EXPECT_TRUE(has(
      ReadTomlError("[fleet]\nstarts = [[0, 0], [1, 1]]\n" + free + "[train]\ngrid_sides = [5]\n"),
      "fleet.starts are cells of one grid"));
  EXPECT_TRUE(
      has(ReadTomlError("[comms]\nugv_cell = [1, 1]\n" + free + "[train]\ngrid_sides = [5]\n"),
          "comms.ugv_cell"));
  EXPECT_TRUE(has(ReadTomlError("[map]\nfile = \"x.map\"\n" + free + "[train]\ngrid_sides = [5]\n"),
                  "map.file = \"x.map\" has one size"));
  EXPECT_NE(ReadTomlError(free + "[train]\ngrid_sides = [1]\n"), "");    // out of range
  EXPECT_NE(ReadTomlError(free + "[train]\ngrid_sides = [300]\n"), "");  // the replay's limit
}

}  // namespace
}  // namespace sert::train
