// The `sert` command line, run as a process: simulate's outputs, the one-line errors with
// exit code 2 for bad input, `map show`, --help and --version.
#include <gmock/gmock.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "common/sert_process.h"
#include "sert/core/config.h"
#include "sert/world/scenario.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

using sert::testutil::Slurp;
const std::string kMaps = SERT_MAPS_DIR;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

class SertCli : public sert::testutil::SertProcess {
 protected:
  // Expects exit code 2 and exactly one line `sert: error: ...` on stderr.
  void ExpectInputError(const std::string& args, const std::string& fragment) {
    SCOPED_TRACE(args);
    EXPECT_EQ(Run(args), 2) << err_;
    const auto lines = Lines(err_);
    ASSERT_EQ(lines.size(), 1u) << err_;
    EXPECT_THAT(lines[0], StartsWith("sert: error: "));
    EXPECT_THAT(lines[0], HasSubstr(fragment));
  }

  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
};

TEST_F(SertCli, SimulateGreedyOnPaperSmall) {
  ASSERT_EQ(Run("simulate --preset paper-small --planner greedy --episodes 25 --seed 3 --out out"),
            0)
      << err_;
  const auto csv = Lines(Slurp(dir_ / "out/metrics.csv"));
  ASSERT_EQ(csv.size(), 26u);  // header + one row per episode
  EXPECT_THAT(csv[0], StartsWith("episode,seed,success,"));
  EXPECT_THAT(csv[0], HasSubstr(",coverage_time_s,"));
  EXPECT_THAT(csv[0], HasSubstr(",lb_steps,lb_s,lb_gap"));
  EXPECT_THAT(csv[1], StartsWith("0,"));
  EXPECT_THAT(csv[25], StartsWith("24,"));

  const auto summary = nlohmann::json::parse(Slurp(dir_ / "out/summary.json"));
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 1.0);
  EXPECT_EQ(summary["episodes"].get<int>(), 25);
  EXPECT_EQ(summary["planner"], "greedy");
  EXPECT_EQ(summary["seed"].get<int>(), 3);
  EXPECT_EQ(summary["scenario"], "paper-small");
  EXPECT_EQ(summary["config"]["fleet"]["uavs"].get<int>(), 2);
  EXPECT_GE(summary["mean_lb_gap"].get<double>(), 0.0);
  EXPECT_GT(summary["metrics"]["coverage_time_s"]["mean"].get<double>(), 0.0);
  EXPECT_TRUE(summary["metrics"]["coverage_time_s"].contains("std"));

  // The resolved config reads back as a scenario.
  const auto cfg = sert::config::Read<sert::world::ScenarioConfig>(
      sert::config::ParseTomlFile((dir_ / "out/config.toml").string()), "config.toml");
  EXPECT_EQ(cfg.fleet.uavs, 2);
  EXPECT_EQ(cfg.map.obstacles, 1);

  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  EXPECT_THAT(out_, HasSubstr("coverage time"));
  EXPECT_THAT(out_, HasSubstr("overlap cells"));
  EXPECT_THAT(out_, HasSubstr("gap to lower bound"));
  EXPECT_TRUE(err_.empty()) << err_;  // no progress line when stdout is not a terminal
}

TEST_F(SertCli, SimulateOptimalOnPaperSmall) {
  ASSERT_EQ(Run("simulate --preset paper-small --planner optimal --episodes 3 --seed 1 --out o"), 0)
      << err_;
  const auto summary = nlohmann::json::parse(Slurp(dir_ / "o/summary.json"));
  EXPECT_EQ(summary["planner"], "optimal");
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 1.0);
  // 24 free cells, 2 UAVs: at least 11 steps of 10 s.
  EXPECT_GE(summary["metrics"]["coverage_time_s"]["min"].get<double>(), 110.0);
  EXPECT_GE(summary["mean_lb_gap"].get<double>(), 0.0);
}

TEST_F(SertCli, SetOverridesReachTheResolvedConfig) {
  ASSERT_EQ(Run("simulate --preset paper-large --planner boustrophedon --episodes 2 --out out "
                "--set fleet.uavs=3 --set map.obstacles=2 --set 'rewards.preset=\"shaped\"' "
                "--set rewards.new_cell=1.0 --set rewards.step=-0.1"),
            0)
      << err_;
  const auto summary = nlohmann::json::parse(Slurp(dir_ / "out/summary.json"));
  EXPECT_EQ(summary["config"]["fleet"]["uavs"].get<int>(), 3);
  EXPECT_EQ(summary["config"]["map"]["obstacles"].get<int>(), 2);
  EXPECT_EQ(summary["config"]["rewards"]["preset"], "shaped");
  EXPECT_THAT(Lines(Slurp(dir_ / "out/metrics.csv"))[0], HasSubstr("new_cells_uav2"));
}

TEST_F(SertCli, ScenarioFileWithRelativeMapAndTraceReplay) {
  fs::create_directories(dir_ / "scen");
  Write("scen/corridor.txt", "U....\n.#.#.\n....U\n");
  Write("scen/s.toml", "[map]\nfile = \"corridor.txt\"\nobstacles = 0\n");
  // Run from another folder: the map path resolves against the scenario's folder.
  ASSERT_EQ(Run("simulate --scenario scen/s.toml --planner greedy --episodes 1 --seed 9 "
                "--out a --trace a/trace.csv"),
            0)
      << err_;
  const auto trace = Lines(Slurp(dir_ / "a/trace.csv"));
  ASSERT_GE(trace.size(), 2u);
  EXPECT_EQ(trace[0],
            "episode,step,uav,row,col,action,blocked,reward,connected,covered,alive,returned,"
            "overlap,heard,pred_row,pred_col,predicted,reverted,known,layout");
  // The trace's step, uav and action columns are a plan that replays the same episode.
  std::string plan = "step,uav,action\n";
  for (size_t k = 1; k < trace.size(); ++k) {
    std::vector<std::string> f;
    std::stringstream ss(trace[k]);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    plan += f[1] + "," + f[2] + "," + f[5] + "\n";
  }
  Write("plan.csv", plan);
  ASSERT_EQ(Run("simulate --scenario scen/s.toml --planner plan --plan plan.csv --episodes 1 "
                "--seed 9 --out b"),
            0)
      << err_;
  EXPECT_EQ(Slurp(dir_ / "a/metrics.csv"), Slurp(dir_ / "b/metrics.csv"));
  const auto summary = nlohmann::json::parse(Slurp(dir_ / "b/summary.json"));
  EXPECT_EQ(summary["scenario"], "s");
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 1.0);
}

TEST_F(SertCli, BadInputIsOneLineAndExitCode2) {
  const std::string base = "simulate --planner greedy --episodes 1 --out out ";
  ExpectInputError(base + "--preset paper-huge", "unknown preset 'paper-huge'");
  ExpectInputError(base + "--preset paper-small --set fleet.wings=2",
                   "unknown key 'wings' in table [fleet]");
  ExpectInputError(base + "--preset paper-small --set fleet.uavs=65",
                   "fleet.uavs = 65 is out of range [1, 64]");
  ExpectInputError(base + "--preset paper-small --set fleet.uavs", "expected key=value");
  ExpectInputError(base + "--preset paper-small --set fleet.uavs=two", "fleet.uavs");
  ExpectInputError(base, "--scenario FILE");
  ExpectInputError(base + "--preset paper-small --scenario x.toml", "excludes");
  ExpectInputError(base + "--scenario missing.toml", "missing.toml");
  const std::string bad_map = Write("bad.map", "...\n.x.\n");
  ExpectInputError(base + "--preset paper-small --map " + bad_map, "bad.map:2:2: unknown cell");
  ExpectInputError("simulate --preset paper-small --planner greedy --episodes 1",
                   "--out is required");
  ExpectInputError("simulate --preset paper-small --episodes 1 --out out", "--planner");
  ExpectInputError("simulate --preset paper-small --planner astar --out out", "astar");
  ExpectInputError("simulate --preset paper-small --planner greedy --episodes 0 --out out",
                   "--episodes");
  ExpectInputError("simulate --preset paper-small --planner plan --out out", "--plan FILE");
  const std::string bad_plan = Write("bad.csv", "step,uav,action\n0,0,up\n0,1,hover\n");
  ExpectInputError("simulate --preset paper-small --planner plan --out out --plan " + bad_plan,
                   "bad.csv:3: unknown action 'hover'");
  ExpectInputError("simulate --preset paper-large --planner optimal --episodes 1 --out out",
                   "planner 'optimal') handles at most 36 free cells, free cells x UAVs <= 75 "
                   "and 4 UAVs; this episode has ");
  ExpectInputError("simulate --preset paper-large --planner optimal-online --episodes 1 --out out",
                   "planner 'optimal-online') handles at most 36 free cells");
  ExpectInputError("map show nowhere.map", "nowhere.map");
  ExpectInputError("", "give a command: simulate, ");
  ExpectInputError("fly", "fly");
  EXPECT_FALSE(fs::exists(dir_ / "out"));  // nothing written on bad input
}

TEST_F(SertCli, MapShowPrintsTheGrid) {
  ASSERT_EQ(Run("map show " + kMaps + "/real.map"), 0) << err_;
  const auto lines = Lines(out_);
  ASSERT_FALSE(lines.empty());
  EXPECT_THAT(lines[0], HasSubstr("10 rows x 6 cols, 46 free cells"));
  int grid_rows = 0;
  for (const auto& line : lines) {
    if (line.size() == 6 && line.find_first_not_of("#.U") == std::string::npos) ++grid_rows;
  }
  EXPECT_EQ(grid_rows, 10);
  EXPECT_EQ(lines[1], "..##..");

  Write("starts.txt", "U.#\n..U\n");
  ASSERT_EQ(Run("map show starts.txt"), 0) << err_;
  EXPECT_THAT(out_, HasSubstr("2 start cells"));
  EXPECT_THAT(out_, HasSubstr("U.#\n..U\n"));
}

// Issue 12: each of these used to exit 1, run to the end first, or be accepted silently.
TEST_F(SertCli, OutputPathsAreCheckedBeforeAnyWorkWithExitCode2) {
  const std::string sim = "simulate --preset paper-small --planner greedy --episodes 2 ";
  Write("a_file", "x");
  ExpectInputError(sim + "--out a_file", "--out 'a_file' is a file, expected a folder");
  ExpectInputError(sim + "--out ''", "--out is empty");
  ExpectInputError(sim + "--out /proc/sert_out", "cannot write in");
  ExpectInputError(sim + "--out o --trace o/metrics.csv", "is the same file as the output");
  EXPECT_FALSE(fs::exists(dir_ / "o" / "metrics.csv"));
  ExpectInputError("train --preset paper-small --episodes 1 --out a_file",
                   "--out 'a_file' is a file, expected a folder");
}

TEST_F(SertCli, AWriteThatFailsPartwayLeavesNoneOfTheOutputs) {
  const std::string sim =
      "simulate --preset paper-small --planner greedy --episodes 40 --seed 4 --trace ";
  ASSERT_EQ(Run(sim + "t.csv --out o"), 0) << err_;
  // A file-size limit between the largest other output and the trace: the trace's write
  // fails as on a full disk (EFBIG, with SIGXFSZ ignored as exec keeps it).
  uintmax_t others = 0;
  for (const char* f : {"metrics.csv", "summary.json", "config.toml"}) {
    others = std::max(others, fs::file_size(dir_ / "o" / f));
  }
  const uintmax_t trace = fs::file_size(dir_ / "t.csv");
  ASSERT_GT(trace, others + 4096);
  const uintmax_t limit_kib = (others + trace) / 2 / 1024;
  const std::string cmd = "cd '" + dir_.string() + "' && bash -c \"trap '' XFSZ; ulimit -f " +
                          std::to_string(limit_kib) + "; exec '" + sert::testutil::kSertBinary +
                          "' " + sim + "u/t.csv --out p\" >stdout 2>stderr";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 2);
  const std::string err = Slurp(dir_ / "stderr");
  EXPECT_THAT(err, StartsWith("sert: error: cannot write 'u/t.csv': File too large")) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  for (const char* f : {"metrics.csv", "summary.json", "config.toml"}) {
    EXPECT_FALSE(fs::exists(dir_ / "p" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir_ / "u" / "t.csv"));
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST_F(SertCli, MergeChecksAShardsExperimentFileWithExitCode2) {
  const auto shard = [&](const std::string& seeds) {
    fs::create_directories(dir_ / "s");
    Write("s/experiment.json",
          "{\"name\": \"fig5-6\", \"size\": \"quick\", \"seeds\": " + seeds +
              ", \"train_episodes\": 1, \"eval_episodes\": 1, \"learner_preset\": "
              "\"strong-average\", \"shard\": \"0/2\"}\n");
  };
  // A million seeds planned work past any limit; a string was a raw type error (exit 1).
  shard("1000000");
  EXPECT_EQ(Run("experiment merge s --no-plots --out m", 120), 2) << err_;
  EXPECT_THAT(err_, HasSubstr("s/experiment.json: seeds = 1000000 is not an integer in [1, 1000]"));
  shard("\"5\"");
  ExpectInputError("experiment merge s --no-plots --out m",
                   "s/experiment.json: seeds = \"5\" is not an integer in [1, 1000]");
  EXPECT_FALSE(fs::exists(dir_ / "m" / "experiment.json"));
}

TEST_F(SertCli, SeedsOutOfRangeAreRefusedNotWrapped) {
  const std::string sim = "simulate --preset paper-small --planner greedy --episodes 1 --out o ";
  ExpectInputError(sim + "--seed -1",
                   "--seed = '-1' is not an integer in [0, 9223372036854775807]");
  ExpectInputError(sim + "--seed 99999999999999999999", "--seed = '99999999999999999999'");
  ExpectInputError("train --preset paper-small --seed -1 --out r", "--seed = '-1'");
}

TEST_F(SertCli, TrainUsesTheDefaultLearnerUnlessAPresetIsNamed) {
  // No --learner-preset: dqfd-rollout for every algorithm (QMIX's margin acts on each UAV's
  // utility); `paper` keeps Table 1's values. No training step runs (learning_starts) and the
  // demonstrations are cut short: the test is about the config (fast under ASan).
  const std::string quick =
      " --set learner.learning_starts=100000 --set learner.demo_episodes=1 "
      "--set learner.pretrain_steps=1 ";
  for (const char* algo : {"sert-dqn", "qmix"}) {
    const std::string d = std::string("d-") + algo;
    ASSERT_EQ(Run("train --preset paper-small --algo " + std::string(algo) +
                  " --episodes 2 --seed 1 --out " + d + quick),
              0)
        << err_;
    EXPECT_THAT(out_, HasSubstr("learner preset dqfd-rollout"));
    const std::string c = Slurp(dir_ / d / "config.toml");
    EXPECT_THAT(c, HasSubstr("observation = 'window'"));
    EXPECT_THAT(c, HasSubstr("shared_network = true"));
    EXPECT_THAT(c, HasSubstr("demonstrations = 'rollout'"));
    EXPECT_THAT(c, HasSubstr("expert_labels = true"));
    EXPECT_THAT(c, HasSubstr("train_every = 8"));
    EXPECT_THAT(c, HasSubstr("margin_costs = 'ties'"));
    EXPECT_THAT(c, HasSubstr("policy_average = 0.005"));
  }
  ASSERT_EQ(Run("train --preset paper-small --learner-preset paper --episodes 2 --seed 1 --out p"
                " --set learner.learning_starts=100000"),
            0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("learner preset paper"));
  const std::string p = Slurp(dir_ / "p" / "config.toml");
  EXPECT_THAT(p, Not(HasSubstr("observation = 'window'")));
  EXPECT_THAT(p, HasSubstr("shared_network = false"));
  ExpectInputError("train --preset paper-small --learner-preset fast --out f",
                   "unknown learner preset 'fast'");
  EXPECT_FALSE(fs::exists(dir_ / "f"));
}

TEST_F(SertCli, TheCommittedModelsEvaluate) {
  // models/ (models/README.md): paper-small and paper-large, the default learner; paper-small-
  // exact, dqfd-exact. Evaluation is a pure function of the model and the code, so a change
  // that breaks a model's file or its observation encoding shows here: every episode is
  // finished, without the loop guard.
  for (const auto& [model, episodes, seed] :
       {std::tuple{"paper-small", 20, 7}, std::tuple{"paper-large", 5, 1},
        std::tuple{"paper-small-exact", 20, 7}}) {
    const std::string dir = std::string(SERT_SOURCE_DIR) + "/models/" + model;
    ASSERT_EQ(Run(fmt::format("eval --run {} --episodes {} --seed {} --out r-{}", dir, episodes,
                              seed, model)),
              0)
        << err_;
    EXPECT_THAT(out_, HasSubstr("success rate        100.0 %")) << model;
    EXPECT_TRUE(fs::exists(dir_ / ("r-" + std::string(model)) / "metrics.csv"));
  }
}

TEST_F(SertCli, TheGeneralModelFliesGeneratedLayoutsWithTheLoopGuard) {
  // models/general (docs/results/layouts): trained on mixed layouts of 15 x 15 and 25 x 25, it
  // finishes every mission with the loop guard on its own config and on a 15 x 15 family.
  const std::string dir = std::string(SERT_SOURCE_DIR) + "/models/general";
  ASSERT_EQ(Run(fmt::format("eval --run {} --loop-guard --episodes 4 --seed 3 --out g1", dir)), 0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  ASSERT_EQ(Run(fmt::format("eval --run {} --preset paper-large --set map.generator='\"offices\"' "
                            "--set map.generator_density=0.25 --set map.obstacles=0 --loop-guard "
                            "--episodes 4 --seed 3 --out g2",
                            dir)),
            0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
}

TEST_F(SertCli, TheGeneralModelFliesSertDqnPlusOnAGridItNeverSaw) {
  // models/general's mixer reads the summary state (learner.mixer_state = "summary"), so
  // SERT-DQN+ keeps its intermediate network on 40 x 40 offices under comm loss; the grid-state
  // models/paper-large is refused there (AWindowModelFliesAnotherMapButSertDqnPlusNeedsItsOwnSize).
  const std::string dir = std::string(SERT_SOURCE_DIR) + "/models/general";
  ASSERT_EQ(Run(fmt::format("eval --run {} --preset paper-large --set area.width_m=8000 "
                            "--set area.height_m=8000 --set fleet.endurance_s=40000 "
                            "--set map.generator='\"offices\"' --set map.generator_density=0.25 "
                            "--set map.obstacles=0 --set faults.random_comm_loss_rate=0.1 "
                            "--set faults.random_comm_loss_min_steps=5 "
                            "--set faults.random_comm_loss_max_steps=15 --algo sert-dqn+ "
                            "--loop-guard --episodes 2 --seed 3 --out plus40",
                            dir)),
            0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  EXPECT_THAT(Slurp(dir_ / "plus40" / "summary.json"), HasSubstr("\"policy\": \"sert-dqn+\""));
}

TEST_F(SertCli, TheFleetFreeGeneralModelFliesSertDqnPlusWithALargerFleetOnALargerGrid) {
  // models/general-fleet (learner.uav_id_input = false, learner.mixer_per_uav = true, trained
  // with 5 UAVs on 15 x 15 and 25 x 25) flies 12 UAVs on 90 x 90 cells with SERT-DQN+ under comm
  // loss: its intermediate network fits that fleet and grid, the window frame runs on a crop;
  // with the loop guard every mission finishes.
  const std::string dir = std::string(SERT_SOURCE_DIR) + "/models/general-fleet";
  ASSERT_EQ(Run(fmt::format("eval --run {} --preset paper-large --set fleet.uavs=12 "
                            "--set map.obstacles=0 --set area.width_m=18000 "
                            "--set area.height_m=18000 --set fleet.endurance_s=100000 "
                            "--set faults.random_comm_loss_rate=0.1 "
                            "--set faults.random_comm_loss_min_steps=5 "
                            "--set faults.random_comm_loss_max_steps=15 --algo sert-dqn+ "
                            "--loop-guard --episodes 2 --seed 3 --out big",
                            dir)),
            0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  EXPECT_THAT(Slurp(dir_ / "big" / "summary.json"), HasSubstr("\"policy\": \"sert-dqn+\""));
  // eval flies the run's learner: a --set of a learner key is refused, not ignored.
  ExpectInputError(fmt::format("eval --run {} --set learner.uav_id_input=true --episodes 1 "
                               "--out refused",
                               dir),
                   "--set learner.uav_id_input=true: eval flies the run's trained learner");
}

TEST_F(SertCli, ARunTrainedOverSeveralGridSidesFliesAMapAndRenders) {
  // train.grid_sides names its training's grids, not the grid the run flies: eval with --map
  // and render with a map.file override fly that one map (both were refused, naming the sides).
  ASSERT_EQ(Run("train --preset paper-small --learner-preset dqn-window "
                "--set 'train.grid_sides=[4, 5]' --set learner.mixer_state='\"summary\"' "
                "--episodes 2 --seed 1 --threads 1 --out sides"),
            0)
      << err_;
  ASSERT_EQ(Run("eval --run sides --map floor_small --loop-guard --episodes 1 --seed 1 --out e"), 0)
      << err_;
  EXPECT_THAT(Slurp(dir_ / "e" / "summary.json"), HasSubstr("floor_small"));
  const std::string map = std::string(SERT_SOURCE_DIR) + "/maps/floor_small.map";
  ASSERT_EQ(
      Run(fmt::format("render --run sides --set map.file='\"{}\"' --seed 1 --html v.html", map)), 0)
      << err_;
  EXPECT_TRUE(fs::exists(dir_ / "v.html"));
}

TEST_F(SertCli, AWindowModelFliesAnotherMapButSertDqnPlusNeedsItsOwnSize) {
  // models/paper-large (15 x 15, 5 UAVs, the window observation) on the 20 x 10 sample map:
  // its shared network flies it; SERT-DQN+ needs the mixer trained for the run's grid and is
  // refused in one line.
  const std::string large = std::string(SERT_SOURCE_DIR) + "/models/paper-large";
  ASSERT_EQ(Run("eval --run " + large + " --map floor_small --episodes 3 --seed 1 --out m"), 0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  ExpectInputError(
      "eval --run " + large + " --map floor_small --algo sert-dqn+ --episodes 1 --out p",
      "sert-dqn+ needs the run's intermediate network");
  // And a 5 x 5 model of 2 UAVs flies 15 x 15 with 5.
  const std::string exact = std::string(SERT_SOURCE_DIR) + "/models/paper-small-exact";
  ASSERT_EQ(Run("eval --run " + exact + " --preset paper-large --episodes 1 --seed 1 --out x"), 0)
      << err_;
}

TEST_F(SertCli, EvalWithTheLoopGuardReportsItsMoves) {
  // --loop-guard (fault/loop_guard.h): the same model, the guard's overrides a column of
  // metrics.csv, and whether it was on in summary.json.
  const std::string run = std::string(SERT_SOURCE_DIR) + "/models/paper-small";
  ASSERT_EQ(Run("eval --run " + run + " --episodes 20 --seed 7 --out plain"), 0) << err_;
  ASSERT_EQ(Run("eval --run " + run + " --episodes 20 --seed 7 --loop-guard --out guarded"), 0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("loop-guard moves"));
  EXPECT_THAT(Slurp(dir_ / "guarded" / "summary.json"), HasSubstr("\"loop_guard\": true"));
  EXPECT_THAT(Slurp(dir_ / "plain" / "summary.json"), HasSubstr("\"loop_guard\": false"));
  const std::string csv = Slurp(dir_ / "guarded" / "metrics.csv");
  EXPECT_THAT(csv.substr(0, csv.find('\n')), HasSubstr("loop_guard_overrides"));
}

TEST_F(SertCli, EvalWithTheLookaheadFliesTheUgvsRolloutOverTheNetwork) {
  // --lookahead K (fault/learned_lookahead.h) on models/paper-large: every mission finished,
  // the moves it changed reported, and K in summary.json; K outside [0, 100000] refused.
  const std::string run = std::string(SERT_SOURCE_DIR) + "/models/paper-large";
  ASSERT_EQ(Run("eval --run " + run + " --episodes 3 --seed 1 --lookahead 100000 --out la"), 0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("success rate        100.0 %"));
  EXPECT_THAT(out_, HasSubstr("lookahead moves"));
  const std::string summary = Slurp(dir_ / "la" / "summary.json");
  EXPECT_THAT(summary, HasSubstr("\"lookahead\": 100000"));
  EXPECT_THAT(summary, HasSubstr("lookahead_overrides_per_episode"));
  ExpectInputError("eval --run " + run + " --episodes 1 --lookahead 100001 --out x", "--lookahead");
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(SertCli, EvalWithAMovePriorFliesTheNetworkPlusTheMoveScalars) {
  // --move-prior BETA (agents::Learner::SetMovePrior) on models/paper-large, trained without
  // one: 0 flies the network as it is, 100 lets the window's move scalars decide (another
  // policy: on 5 x 5 paper-small's network already moves as they say); BETA in summary.json; out of
  // range, or a run without the window observation, refused in one line.
  const std::string run = std::string(SERT_SOURCE_DIR) + "/models/paper-large";
  ASSERT_EQ(Run("eval --run " + run + " --episodes 3 --seed 1 --out plain"), 0) << err_;
  ASSERT_EQ(Run("eval --run " + run + " --episodes 3 --seed 1 --move-prior 0 --out zero"), 0)
      << err_;
  ASSERT_EQ(Run("eval --run " + run + " --episodes 3 --seed 1 --move-prior 100 --out high"), 0)
      << err_;
  EXPECT_THAT(out_, HasSubstr("move prior          100"));
  EXPECT_EQ(Slurp(dir_ / "zero" / "metrics.csv"), Slurp(dir_ / "plain" / "metrics.csv"));
  EXPECT_NE(Slurp(dir_ / "high" / "metrics.csv"), Slurp(dir_ / "plain" / "metrics.csv"));
  EXPECT_THAT(Slurp(dir_ / "high" / "summary.json"), HasSubstr("\"move_prior\": 100"));
  EXPECT_THAT(Slurp(dir_ / "plain" / "summary.json"), HasSubstr("\"move_prior\": 0"));
  ExpectInputError("eval --run " + run + " --episodes 1 --move-prior 101 --out x", "--move-prior");
  ASSERT_EQ(Run("train --preset paper-small --learner-preset paper --episodes 1 --seed 1 --out a"
                " --set learner.learning_starts=100000"),
            0)
      << err_;
  ExpectInputError("eval --run a --episodes 1 --move-prior 1 --out y",
                   "--move-prior 1 adds the window observation's move scalars");
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  EXPECT_FALSE(fs::exists(dir_ / "y"));
}

TEST_F(SertCli, ResumeRefusesTheOptionsItWouldIgnore) {
  for (const char* option :
       {"--episodes 5", "--seed 3", "--algo madqn", "--map floor_small", "--fleet-sizes 1,2",
        "--threads 1", "--out x", "--preset paper-small"}) {
    std::string name(option);
    name = name.substr(0, name.find(' '));
    ExpectInputError(std::string("train --resume r ") + option, name + " would be ignored");
  }
}

TEST_F(SertCli, SetValuesThatSmuggleATableAreRefused) {
  ExpectInputError(
      "simulate --preset paper-small --planner greedy --episodes 1 --out o "
      "--set \"$(printf 'fleet.uavs=2\\n[learner]\\nalgo = 1')\"",
      "control character");
  ExpectInputError(
      "simulate --preset paper-small --planner greedy --episodes 1 --out o "
      "--set 'rewards.preset=\"custom\"' --set rewards.step=inf",
      "is not a finite number");
}

TEST_F(SertCli, MessagesAreOneBoundedLineWithControlBytesEscaped) {
  Write("bom.map", "\xEF\xBB\xBF..\n..\n");
  ExpectInputError("map show bom.map", "byte-order mark");
  fs::create_directories(dir_ / "a_folder");
  ExpectInputError("map show a_folder", "it is a folder");
  Write("long.csv", "step,uav,action\n" + std::string(1'000'000, '7') + ",0,up\n");
  ExpectInputError(
      "simulate --preset paper-small --planner plan --plan long.csv --episodes 1 --out o",
      "(1000000 bytes)");
  EXPECT_LT(err_.size(), 2100u);
}

TEST_F(SertCli, HelpAndVersion) {
  EXPECT_EQ(Run("--version"), 0);
  EXPECT_THAT(out_, StartsWith("sert "));
  EXPECT_EQ(Run("--help"), 0);
  EXPECT_THAT(out_, HasSubstr("simulate"));
  EXPECT_EQ(Run("simulate --help"), 0);
  EXPECT_THAT(out_, HasSubstr("--planner"));
  EXPECT_THAT(out_, HasSubstr("--set"));
  EXPECT_EQ(Run("map show --help"), 0);
  EXPECT_THAT(out_, HasSubstr("FILE"));
}

}  // namespace
