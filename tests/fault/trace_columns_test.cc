// The --trace CSV's viewer columns (planners/trace.h) under the fault runner: SERT-DQN+ on an
// open grid while UAV 1 is lost for good (the UGV predicts it, then it flies home and
// returns) and UAV 2 fails, and a greedy fleet whose UGV guesses a lost UAV wrong (its
// predicted cells revert); each column is checked against what the environment showed at
// that step, recorded beside the trace.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fault_test_util.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT
using Cells = std::set<std::pair<int, int>>;

// What the environment shows after every step: each UAV's prediction layer, the covered
// cells and the UGV's obstacles; and the returns reported.
class Recorder : public planners::TraceSink {
 public:
  struct Step {
    std::vector<Cells> layer;
    Cells covered;
    Cells ugv_obstacles;
  };
  void OnStep(const world::Env& env) override {
    Step s;
    s.layer.resize(static_cast<size_t>(env.num_uavs()));
    for (int k = 0; k < env.rows() * env.cols(); ++k) {
      const world::Pos p = env.truth().At(k);
      for (int i = 0; i < env.num_uavs(); ++i) {
        if (env.Predicted(i, k)) s.layer[static_cast<size_t>(i)].insert({p.row, p.col});
      }
      if (env.Covered(p)) s.covered.insert({p.row, p.col});
      if (env.ugv_cdm()[k] == static_cast<uint8_t>(world::Cell::kObstacle)) {
        s.ugv_obstacles.insert({p.row, p.col});
      }
    }
    steps.push_back(std::move(s));
  }
  void OnReturn(const world::Env& env, int uav) override {
    returns.push_back({env.step() - 1, uav});
  }
  std::vector<Step> steps;
  std::vector<std::pair<int, int>> returns;  // (step, uav)
};

class Both : public planners::TraceSink {
 public:
  Both(planners::TraceSink& a, planners::TraceSink& b) : a_(a), b_(b) {}
  void OnStep(const world::Env& env) override {
    a_.OnStep(env);
    b_.OnStep(env);
  }
  void OnReturn(const world::Env& env, int uav) override {
    a_.OnReturn(env, uav);
    b_.OnReturn(env, uav);
  }

 private:
  planners::TraceSink& a_;
  planners::TraceSink& b_;
};

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, sep);) out.push_back(f);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

Cells ParseCells(const std::string& text) {
  Cells out;
  for (const std::string& c : Split(text, ';')) {
    const auto rc = Split(c, ':');
    out.insert({std::stoi(rc.at(0)), std::stoi(rc.at(1))});
  }
  return out;
}

// The trace's rows as column -> value maps.
std::vector<std::map<std::string, std::string>> Rows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto names = Split(line, ',');
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = Split(line, ',');
    EXPECT_EQ(f.size(), names.size()) << line;
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < names.size() && k < f.size(); ++k) row[names[k]] = f[k];
    rows.push_back(std::move(row));
  }
  return rows;
}

struct Totals {
  int predicted = 0;
  int reverted = 0;
  int returned = 0;
};

// A UGV that guesses a lost UAV flies to the far corner: wrong, so its cells revert.
class FarCornerGuess : public UgvHook {
 public:
  void BeforeStep(world::Env& env, const uint8_t* /*returning*/) override {
    for (int j = 0; j < env.num_uavs(); ++j) {
      if (!env.alive(j) || env.UgvHears(j)) continue;
      const world::Pos from = env.UgvBelievedPos(j);
      if (!from.Valid()) continue;
      world::Pos to = from;
      if (to.col + 1 < env.cols()) {
        ++to.col;
      } else if (to.row + 1 < env.rows()) {
        ++to.row;
      }
      if (!env.truth().Blocked(to)) env.Predict(j, to);
    }
  }
  PredictionStats prediction_stats() const override { return {}; }
};

// Flies `episodes` episodes of `cfg` with `policy` and `hook` and checks every row of their
// traces against the environment.
void CheckTraces(const world::ScenarioConfig& cfg, world::Policy& policy, UgvHook* hook,
                 int episodes, Totals& totals) {
  world::Env env(world::World::Make(cfg));
  int& predicted_total = totals.predicted;
  int& reverted_total = totals.reverted;
  int& returned_total = totals.returned;
  for (int episode = 0; episode < episodes; ++episode) {
    SCOPED_TRACE(episode);
    planners::CsvTrace csv;
    Recorder rec;
    Both both(csv, rec);
    const FaultEpisode e =
        RunFaultEpisode(env, policy, hook, planners::EpisodeSeed(8, episode), &both);
    const auto rows = Rows(csv.text());
    ASSERT_FALSE(rows.empty());
    // The layout: on the first row only, the episode's grid, starts, UGV and obstacles.
    std::istringstream words(rows[0].at("layout"));
    std::map<std::string, std::string> layout;
    for (std::string word; words >> word;) {
      layout[word.substr(0, word.find('='))] = word.substr(word.find('=') + 1);
    }
    EXPECT_EQ(layout["rows"], std::to_string(env.rows()));
    EXPECT_EQ(layout["cols"], std::to_string(env.cols()));
    EXPECT_EQ(layout["dt"], "10");
    EXPECT_EQ(layout["cover"], std::to_string(e.metrics.cells_to_cover));
    EXPECT_EQ(layout["ugv"],
              std::to_string(env.ugv_cell().row) + ":" + std::to_string(env.ugv_cell().col));
    Cells starts, obstacles;
    for (const world::Pos p : env.starts()) starts.insert({p.row, p.col});
    for (int k = 0; k < env.rows() * env.cols(); ++k) {
      if (env.truth().BlockedAt(k))
        obstacles.insert({env.truth().At(k).row, env.truth().At(k).col});
    }
    EXPECT_EQ(ParseCells(layout["starts"]), starts);
    EXPECT_EQ(ParseCells(layout["obstacles"]), obstacles);
    EXPECT_EQ(obstacles.size(), static_cast<size_t>(cfg.map.obstacles));

    std::vector<Cells> layer(3);
    Cells known;
    int overlap = 0, failed_rows = 0, last_step = -1;
    std::vector<std::pair<int, int>> returned;
    for (size_t r = 0; r < rows.size(); ++r) {
      const auto& row = rows[r];
      const int step = std::stoi(row.at("step"));
      const int uav = std::stoi(row.at("uav"));
      const auto& seen = rec.steps.at(static_cast<size_t>(step));
      if (r > 0) {
        EXPECT_TRUE(row.at("layout").empty());
      }
      if (step != last_step) {  // the step's first row: the UGV's new obstacles
        Cells now = known;
        for (const auto& c : ParseCells(row.at("known"))) {
          EXPECT_TRUE(now.insert(c).second);
        }
        EXPECT_EQ(now, seen.ugv_obstacles) << "step " << step;
        known = now;
      } else {
        EXPECT_TRUE(row.at("known").empty());
      }
      last_step = step;
      // The prediction layer: new cells, and cells gone from it that nobody covered.
      Cells& mine = layer[static_cast<size_t>(uav)];
      const Cells& truth = seen.layer[static_cast<size_t>(uav)];
      Cells added, reverted;
      for (const auto& c : truth) {
        if (mine.count(c) == 0) added.insert(c);
      }
      for (const auto& c : mine) {
        if (truth.count(c) == 0 && seen.covered.count(c) == 0) reverted.insert(c);
      }
      EXPECT_EQ(ParseCells(row.at("predicted")), added) << "step " << step << " uav " << uav;
      EXPECT_EQ(ParseCells(row.at("reverted")), reverted) << "step " << step << " uav " << uav;
      predicted_total += static_cast<int>(added.size());
      reverted_total += static_cast<int>(reverted.size());
      mine = truth;
      // No predicted position, no prediction layer (the page relies on it).
      if (row.at("pred_row") == "-1") {
        EXPECT_TRUE(truth.empty());
      }
      overlap += std::stoi(row.at("overlap"));
      if (row.at("alive") == "0") {
        ++failed_rows;
        EXPECT_EQ(uav, cfg.faults.failure.at(0).uav);
      }
      if (row.at("returned") == "1") returned.push_back({step, uav});
    }
    EXPECT_EQ(overlap, e.metrics.overlap_cells);
    EXPECT_EQ(failed_rows, e.metrics.uavs_failed);
    EXPECT_EQ(returned, rec.returns);
    EXPECT_EQ(static_cast<int>(returned.size()), e.faults.uavs_returned);
    returned_total += e.faults.uavs_returned;
  }
}

TEST(TraceColumns, PredictionsRevertsReturnsFailuresAndTheLayoutMatchTheEnvironment) {
  // UAV 1 lost for good flies home after 30 s; UAV 2 fails at step 5.
  world::ScenarioConfig home = OpenScenario(7, 7, {{0, 0}, {6, 6}, {0, 6}});
  home.map.obstacles = 3;
  home.faults.comm_loss.push_back({.uav = 1, .start_step = 1, .end_step = 1000});
  home.faults.max_loss_s = 30;
  home.faults.failure.push_back({.uav = 2, .at_step = 5, .after_cells = -1});
  // UAV 0 lost for steps [1, 12) with no return rule, flying greedy; the UGV guesses wrong.
  world::ScenarioConfig lost = OpenScenario(6, 6, {{0, 0}, {5, 5}});
  lost.map.obstacles = 4;
  lost.faults.comm_loss.push_back({.uav = 0, .start_step = 1, .end_step = 12});
  lost.faults.failure.push_back({.uav = 1, .at_step = 30, .after_cells = -1});
  Totals totals;
  auto w = world::World::Make(home);
  FaultTolerantPolicy plus(FixedLearner(*w, 21), {}, ExecutionMode::kPlus, "sert-dqn+");
  CheckTraces(home, plus, &plus, 4, totals);
  auto greedy = planners::MakePlanner("greedy", *world::World::Make(lost));
  FarCornerGuess guess;
  CheckTraces(lost, *greedy, &guess, 4, totals);
  // The episodes exercised every column: the UGV predicted, reverted and saw UAV 1 home.
  EXPECT_GT(totals.predicted, 0);
  EXPECT_GT(totals.reverted, 0);
  EXPECT_GT(totals.returned, 0);
}

}  // namespace
}  // namespace sert::fault
