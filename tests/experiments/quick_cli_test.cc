// `sert experiment` and `sert render` as processes: every paper spec at its --quick size
// (table2 under the default learner preset, the others under `paper`)
// writes results.csv, summary.json, report.md and each of its plots as PNG and SVG, with
// every number finite; `list` names every spec; bad input is one line and exit code 2; a
// trained run of an experiment renders as a path picture.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "experiments_test_util.h"
#include "sert/core/atomic_file.h"
#include "sert/experiments/algorithms.h"
#include "sert/experiments/run_plan.h"
#include "sert/experiments/specs.h"

namespace sert::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

const std::string kSert = SERT_BINARY_DIR "/apps/sert/sert";

struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

Result RunSert(const std::string& args, const std::string& dir) {
  const std::string cmd =
      "'" + kSert + "' " + args + " >'" + dir + "/stdout' 2>'" + dir + "/stderr'";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(fs::path(dir) / "stdout");
  r.err = ReadFile(fs::path(dir) / "stderr");
  return r;
}

void ExpectFiniteJson(const nlohmann::json& j, const std::string& where) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) ExpectFiniteJson(v, where + "." + k);
  } else if (j.is_array()) {
    for (size_t k = 0; k < j.size(); ++k)
      ExpectFiniteJson(j[k], where + "[" + std::to_string(k) + "]");
  } else {
    EXPECT_FALSE(j.is_null()) << where;
  }
}

class QuickExperiment : public ::testing::TestWithParam<std::string> {};

TEST_P(QuickExperiment, WritesEveryFileWithFiniteNumbers) {
  ASSERT_TRUE(fs::exists(kSert)) << kSert << " is missing: build the sert target first";
  testing::TempDir tmp;
  const std::string out = tmp.Sub("out");
  // The pipeline is the same under every learner preset: table2 runs the default one, the
  // others `paper`, the cheapest per step (README "Speed"), to keep the label short.
  const std::string preset = GetParam() == "table2" ? "" : " --learner-preset paper";
  const Result r = RunSert(
      "experiment run " + GetParam() + " --quick" + preset + " --out '" + out + "'", tmp.Sub(""));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("summary.json, plots\n"));
  const ExperimentSpec& spec = FindSpec(GetParam());
  for (const char* f : {"experiment.json", "results.csv", "summary.json", "report.md",
                        "learning_curves.csv", "coverage_curves.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  for (const Plot& p : spec.plots) {
    for (const char* ext : {".png", ".svg"}) {
      const fs::path file = fs::path(out) / (p.file + ext);
      ASSERT_TRUE(fs::exists(file)) << file;
      EXPECT_GT(fs::file_size(file), 1000u) << file;
    }
  }
  const int rows = testing::ExpectFiniteCsv(ReadFile(fs::path(out) / "results.csv"), 8);
  EXPECT_GT(rows, 0);
  const auto summary = nlohmann::json::parse(ReadFile(fs::path(out) / "summary.json"));
  ExpectFiniteJson(summary, "summary");
  EXPECT_FALSE(summary["cells"].empty());
  const std::string report = ReadFile(fs::path(out) / "report.md");
  EXPECT_THAT(report, HasSubstr("sert experiment run " + GetParam() + " --quick" + preset));
  const bool trains =
      std::any_of(spec.algorithms.begin(), spec.algorithms.end(),
                  [](const std::string& a) { return ModeOf(a).kind != EvalKind::kPlanner; });
  if (trains) {
    EXPECT_THAT(report, HasSubstr(fmt::format("| learner preset | {} ",
                                              preset.empty() ? "dqfd-rollout" : "paper")));
    EXPECT_THAT(report, HasSubstr("| training episodes per run |"));
  } else {  // planners alone: nothing trained, no learner rows
    EXPECT_THAT(report, Not(HasSubstr("| learner preset |")));
    EXPECT_THAT(report, Not(HasSubstr("| training episodes per run |")));
  }
  EXPECT_EQ(summary["learner_preset"], preset.empty() ? "dqfd-rollout" : "paper");
  // Every row of the measured table names its learner.
  EXPECT_THAT(report, HasSubstr("| condition | algorithm | learner |"));
  EXPECT_THAT(report, HasSubstr("| greedy | – (planner) |"));
  if (std::find(spec.algorithms.begin(), spec.algorithms.end(), "sert-dqn") !=
      spec.algorithms.end()) {
    EXPECT_THAT(report, HasSubstr(fmt::format("| sert-dqn | {} |",
                                              preset.empty() ? "dqfd-rollout" : "paper")));
  }
  EXPECT_THAT(report, HasSubstr("## Agreement with the paper"));
  for (const auto& m : UnavailableAlgorithms(spec)) {
    EXPECT_THAT(report, HasSubstr("**Missing: " + m.name + "**"));
  }
  for (const PaperValue& p : spec.paper) {
    EXPECT_THAT(report, HasSubstr(fmt::format("| {} | {} | {} | {} |", p.condition, p.algo,
                                              p.metric, p.value)));
  }
  // A rerun finds every run finished and redoes none.
  const Result again = RunSert(
      "experiment run " + GetParam() + " --quick --no-plots" + preset + " --out '" + out + "'",
      tmp.Sub(""));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("(0 new"));
  EXPECT_THAT(again.out, HasSubstr("summary.json\n"));  // --no-plots: no plots claimed
  EXPECT_THAT(again.out, Not(HasSubstr("plots\n")));
  // The same folder under another learner preset is another experiment: refused up front.
  if (preset.empty()) {
    const Result other = RunSert(
        "experiment run " + GetParam() + " --quick --learner-preset tuned --out '" + out + "'",
        tmp.Sub(""));
    EXPECT_EQ(other.code, 2);
    EXPECT_THAT(other.err, HasSubstr("learner_preset"));
  }
}

std::vector<std::string> SpecNames() {
  std::vector<std::string> names;
  for (const auto& s : PaperSpecs()) names.push_back(s.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Paper, QuickExperiment, ::testing::ValuesIn(SpecNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

TEST(ExperimentCli, ListNamesEverySpecWithItsSizes) {
  testing::TempDir tmp;
  const Result r = RunSert("experiment list", tmp.Sub(""));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& s : PaperSpecs()) EXPECT_THAT(r.out, HasSubstr(s.name + " ")) << s.name;
  EXPECT_THAT(r.out, HasSubstr("quick"));
}

TEST(ExperimentCli, BadInputIsOneLineAndExitCode2) {
  testing::TempDir tmp;
  for (const auto& [args, fragment] : std::vector<std::pair<std::string, std::string>>{
           {"experiment run fig99 --out x", "unknown experiment 'fig99'"},
           {"experiment run fig7 --quick --shard 3/2 --out x", "--shard"},
           {"experiment run fig7 --quick --train-episodes 0 --out x", "--train-episodes"},
           {"experiment merge nowhere --out x", "holds no experiment"},
           {"experiment run fig7 --quick --reuse-training nowhere --out x", "holds no experiment"},
           {"render --run nowhere --out x.png", "not a run directory"},
           {"render --run nowhere --out x.gif", ".png or .svg"}}) {
    SCOPED_TRACE(args);
    const Result r = RunSert(args, tmp.Sub(""));
    EXPECT_EQ(r.code, 2) << r.err;
    const auto lines = testing::Lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_THAT(lines[0], StartsWith("sert: error: "));
    EXPECT_THAT(lines[0], HasSubstr(fragment));
  }
}

TEST(ExperimentCli, ShardsMergeAndRenderAnExperimentsRun) {
  testing::TempDir tmp;
  const std::string a = tmp.Sub("a"), b = tmp.Sub("b"), m = tmp.Sub("m");
  ASSERT_EQ(RunSert("experiment run fig5-6 --quick --seeds 1 --no-plots --shard 0/2 --out " + a,
                    tmp.Sub(""))
                .code,
            0);
  ASSERT_EQ(RunSert("experiment run fig5-6 --quick --seeds 1 --no-plots --shard 1/2 --out " + b,
                    tmp.Sub(""))
                .code,
            0);
  const Result merged = RunSert("experiment merge " + a + " " + b + " --out " + m, tmp.Sub(""));
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_THAT(merged.out, HasSubstr("4 of 4 finished"));  // sert-dqn, madqn, greedy, rollout
  EXPECT_TRUE(fs::exists(fs::path(m) / "paths.png"));
  const std::string run = m + "/runs/uavs2__sert-dqn__s0/train";
  for (const char* ext : {".png", ".svg"}) {
    const std::string pic = tmp.Sub(std::string("render") + ext);
    const Result r = RunSert("render --run " + run + " --seed 3 --out " + pic, tmp.Sub(""));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_GT(fs::file_size(pic), 1000u);
    const auto path = nlohmann::json::parse(ReadFile(tmp.Sub("render.json")));
    EXPECT_EQ(path["uavs"].size(), 2u);
    EXPECT_EQ(path["algo"], "sert-dqn");
  }
}

}  // namespace
}  // namespace sert::experiments
