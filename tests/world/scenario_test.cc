// The scenario config (DESIGN.md §2): reading TOML with its error messages, overrides, the
// resolved-config round trip, the reward presets, fault and start validation, and the
// built-in presets.
#include <gtest/gtest.h>

#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

ScenarioConfig ReadText(std::string_view text) {
  return config::Read<ScenarioConfig>(config::ParseToml(text, "s.toml"), "s.toml");
}

std::string ReadError(std::string_view text) {
  try {
    const ScenarioConfig cfg = ReadText(text);
    World::Make(cfg);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

void ExpectContains(const std::string& msg, std::initializer_list<std::string_view> parts) {
  for (auto p : parts) EXPECT_NE(msg.find(std::string(p)), std::string::npos) << msg;
}

TEST(ScenarioConfig, DefaultsAreThePapers) {
  const ScenarioConfig cfg = ReadText("");
  EXPECT_EQ(cfg.area.width_m, 1000);
  EXPECT_EQ(cfg.area.cell_m, 200);
  EXPECT_EQ(cfg.fleet.uavs, 2);
  EXPECT_EQ(cfg.fleet.speed_mps, 20);
  EXPECT_EQ(cfg.fleet.endurance_s, 1800);
  EXPECT_EQ(cfg.fleet.sense_radius, 1);
  EXPECT_EQ(cfg.map.obstacles, 1);
  EXPECT_FALSE(cfg.rules.mask_known_obstacles);
  EXPECT_TRUE(cfg.rules.finish_on_edge);
  EXPECT_EQ(cfg.comms.ugv_range_m, 0);
  EXPECT_EQ(cfg.comms.peer_range_m, 0);
  EXPECT_EQ(cfg.rewards.preset, "paper");
  EXPECT_EQ(cfg.rewards.new_cell, 0.0);
  EXPECT_EQ(cfg.rewards.new_cell_last, 1.0);
  EXPECT_EQ(cfg.rewards.overlap, -0.5);
  EXPECT_EQ(cfg.rewards.overlap_last, -0.9);
  EXPECT_EQ(cfg.rewards.collision, -1.5);
  EXPECT_EQ(cfg.rewards.collision_last, -1.5);
  EXPECT_EQ(cfg.rewards.step, 0.0);
  auto w = World::Make(cfg);
  EXPECT_EQ(w->rows(), 5);
  EXPECT_EQ(w->cols(), 5);
  EXPECT_EQ(w->num_uavs(), 2);
  EXPECT_EQ(w->UgvCellAt(0), P(2, 2));
}

TEST(ScenarioConfig, ReadsEveryTable) {
  const ScenarioConfig cfg = ReadText(R"(
[area]
width_m = 1400.5
height_m = 600
[map]
obstacles = 0
[fleet]
uavs = 3
starts = [[0, 0], [1, 1], [2, 7]]
sense_radius = 2
[rules]
mask_known_obstacles = true
[comms]
ugv_cell = [1, 2]
peer_range_m = 250
[faults]
random_failure_rate = 0.25
[[faults.comm_loss]]
uav = 1
start_step = 4
end_step = 9
[[faults.failure]]
uav = 2
after_cells = 3
)");
  EXPECT_EQ(cfg.area.width_m, 1400.5);
  EXPECT_EQ(cfg.fleet.starts.size(), 3u);
  EXPECT_EQ(cfg.fleet.starts[2], (std::array<int, 2>{2, 7}));
  EXPECT_EQ(cfg.comms.ugv_cell, std::vector<int>({1, 2}));
  ASSERT_EQ(cfg.faults.comm_loss.size(), 1u);
  EXPECT_EQ(cfg.faults.comm_loss[0].end_step, 9);
  ASSERT_EQ(cfg.faults.failure.size(), 1u);
  EXPECT_EQ(cfg.faults.failure[0].after_cells, 3);
  EXPECT_EQ(cfg.faults.failure[0].at_step, -1);
  auto w = World::Make(cfg);
  EXPECT_EQ(w->rows(), 3);
  EXPECT_EQ(w->cols(), 8);
  EXPECT_EQ(w->UgvCellAt(5), P(1, 2));
}

TEST(ScenarioConfig, UnknownKeyNamesKeyAndTable) {
  ExpectContains(ReadError("[area]\nwidht_m = 3\n"),
                 {"s.toml:2:", "unknown key 'widht_m'", "table [area]", "width_m"});
  ExpectContains(ReadError("speed = 3\n"), {"s.toml:1:", "unknown key 'speed'", "top level"});
  ExpectContains(ReadError("[[faults.failure]]\nuav = 0\nat_step = 1\nwhen = 2\n"),
                 {"s.toml:4:", "unknown key 'when'", "table [faults.failure[0]]"});
}

TEST(ScenarioConfig, OutOfRangeNamesValueAndRange) {
  ExpectContains(ReadError("[fleet]\nuavs = 65\n"),
                 {"s.toml:2:8:", "fleet.uavs = 65 is out of range [1, 64]"});
  ExpectContains(ReadError("[area]\ncell_m = 0\n"), {"area.cell_m = 0 is out of range [0.001,"});
  ExpectContains(ReadError("[map]\nobstacles = -1\n"), {"map.obstacles = -1 is out of range [0,"});
  ExpectContains(ReadError("[faults]\nrandom_failure_rate = 1.5\n"),
                 {"faults.random_failure_rate = 1.5 is out of range [0, 1]"});
  ExpectContains(ReadError("[fleet]\nstarts = [[0, -1]]\nuavs = 1\n"),
                 {"fleet.starts = -1 is out of range [0, 4095]"});
  ExpectContains(ReadError("[area]\nwidth_m = nan\n"),
                 {"area.width_m = nan is not a finite number"});
  ExpectContains(ReadError("[fleet]\nuavs = 99999999999\n"),
                 {"fleet.uavs = 99999999999 is out of range [1, 64]"});
}

TEST(ScenarioConfig, WrongTypeNamesTheExpectation) {
  ExpectContains(ReadError("[fleet]\nuavs = \"two\"\n"),
                 {"s.toml:2:8:", "fleet.uavs = 'two' is not an integer"});
  ExpectContains(ReadError("[fleet]\nuavs = 2.0\n"), {"fleet.uavs = 2.0 is not an integer"});
  ExpectContains(ReadError("[area]\nwidth_m = true\n"), {"area.width_m = true is not a number"});
  ExpectContains(ReadError("[rules]\nfinish_on_edge = 1\n"),
                 {"rules.finish_on_edge = 1 is not true or false"});
  ExpectContains(ReadError("[map]\nfile = 3\n"), {"map.file = 3 is not a string"});
  ExpectContains(ReadError("[fleet]\nstarts = [1, 2]\n"),
                 {"fleet.starts", "is not an array of [2-integer] arrays"});
  ExpectContains(ReadError("[fleet]\nstarts = [[1, 2, 3]]\n"),
                 {"is not an array of [2-integer] arrays"});
  ExpectContains(ReadError("area = 3\n"), {"area = 3 is not a table"});
  ExpectContains(ReadError("[faults]\nfailure = 3\n"),
                 {"faults.failure = 3 is not an array of tables"});
  ExpectContains(ReadError("[rewards]\npreset = \"fancy\"\n"),
                 {"rewards.preset = \"fancy\" is not one of: paper, shaped, custom"});
}

TEST(ScenarioConfig, TomlSyntaxErrorHasFileLineColumn) {
  ExpectContains(ReadError("[area]\nwidth_m = = 3\n"), {"s.toml:2:", "TOML syntax error"});
  const std::string path = WriteTemp("bad_toml", "[fleet]\nuavs = 2\n[area\n");
  try {
    config::ParseTomlFile(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":3:", 0), 0u) << e.what();
  }
  EXPECT_THROW(config::ParseTomlFile("/nonexistent/s.toml"), InputError);
}

TEST(ScenarioConfig, OverridesApply) {
  toml::table t = config::ParseToml(FindPreset("paper-small"), "preset paper-small");
  config::ApplyOverride(t, "area.width_m=3000");
  config::ApplyOverride(t, "fleet.starts=[[0, 0], [1, 1]]");
  config::ApplyOverride(t, "map.file=maps/real.map");  // a bare string
  config::ApplyOverride(t, "rules.finish_on_edge = false");
  config::ApplyOverride(t, "comms.ugv_cell=[3, 4]");
  config::ApplyOverride(t, "rewards.preset=\"shaped\"");
  const ScenarioConfig cfg = config::Read<ScenarioConfig>(t, "preset paper-small");
  EXPECT_EQ(cfg.area.width_m, 3000);
  EXPECT_EQ(cfg.fleet.starts, (std::vector<std::array<int, 2>>{{0, 0}, {1, 1}}));
  EXPECT_EQ(cfg.map.file, "maps/real.map");
  EXPECT_FALSE(cfg.rules.finish_on_edge);
  EXPECT_EQ(cfg.comms.ugv_cell, std::vector<int>({3, 4}));
  EXPECT_EQ(cfg.rewards.preset, "shaped");
  EXPECT_EQ(cfg.fleet.uavs, 2);  // untouched keys keep the preset's values
}

TEST(ScenarioConfig, OverrideErrors) {
  toml::table t;
  ExpectContains(
      [&] {
        try {
          config::ApplyOverride(t, "fleet.uavs");
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      {"--set 'fleet.uavs': expected key=value"});
  EXPECT_THROW(config::ApplyOverride(t, "=3"), InputError);
  EXPECT_THROW(config::ApplyOverride(t, "fleet..uavs=3"), InputError);
  EXPECT_THROW(config::ApplyOverride(t, ".uavs=3"), InputError);
  EXPECT_THROW(config::ApplyOverride(t, "fle et.uavs=3"), InputError);
  config::ApplyOverride(t, "fleet.uavs=3");
  try {
    config::ApplyOverride(t, "fleet.uavs.x=3");
    FAIL();
  } catch (const InputError& e) {
    ExpectContains(e.what(), {"'fleet.uavs' is a value, not a table"});
  }
  // An override of an unknown key is caught when the config is read.
  config::ApplyOverride(t, "fleet.uav=3");
  try {
    config::Read<ScenarioConfig>(t, "--set");
    FAIL();
  } catch (const InputError& e) {
    ExpectContains(e.what(), {"unknown key 'uav'", "table [fleet]"});
  }
  // A value out of range from an override names key, value and range.
  toml::table u;
  config::ApplyOverride(u, "fleet.uavs=65");
  try {
    config::Read<ScenarioConfig>(u, "--set");
    FAIL();
  } catch (const InputError& e) {
    ExpectContains(e.what(), {"fleet.uavs = 65 is out of range [1, 64]"});
  }
}

TEST(ScenarioConfig, WriterReaderRoundTrip) {
  ScenarioConfig cfg;
  cfg.area.width_m = 1234.5;
  cfg.area.cell_from_camera = true;
  cfg.area.camera_half_angle_deg = 30.25;
  cfg.map.file = "maps/with \"quotes\".map";
  cfg.map.obstacles = 3;
  cfg.fleet.uavs = 3;
  cfg.fleet.starts = {{0, 1}, {2, 3}, {4, 5}};
  cfg.fleet.endurance_s = 0.1 + 0.2;  // not exactly representable in short decimal
  cfg.rules.mask_known_obstacles = true;
  cfg.comms.ugv_cell = {2, 2};
  cfg.comms.ugv_path = {{1, 1}, {1, 2}};
  cfg.comms.ugv_range_m = 1e7;
  cfg.rewards = RewardPreset("shaped");
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 3, .end_step = 7});
  cfg.faults.failure.push_back({.uav = 2, .at_step = -1, .after_cells = 3});
  cfg.faults.random_comm_loss_rate = 1.0 / 3.0;
  const std::string text = config::ToToml(cfg);
  const ScenarioConfig back = ReadText(text);
  EXPECT_EQ(config::ToToml(back), text);
  EXPECT_EQ(back.fleet.endurance_s, cfg.fleet.endurance_s);  // bit-exact
  EXPECT_EQ(back.faults.random_comm_loss_rate, cfg.faults.random_comm_loss_rate);
  EXPECT_EQ(back.map.file, cfg.map.file);
  EXPECT_EQ(back.fleet.starts, cfg.fleet.starts);
  EXPECT_EQ(back.rewards.step, -0.1);
  // The defaults round-trip too, including empty arrays and arrays of tables.
  const std::string defaults = config::ToToml(ScenarioConfig{});
  EXPECT_EQ(config::ToToml(ReadText(defaults)), defaults);
  EXPECT_NE(defaults.find("[rewards]"), std::string::npos);
}

TEST(ScenarioConfig, RewardPresets) {
  // A named preset alone selects its table.
  const ScenarioConfig shaped = ReadText("[rewards]\npreset = \"shaped\"\n");
  EXPECT_EQ(shaped.rewards.new_cell, 1.0);
  EXPECT_EQ(shaped.rewards.step, -0.1);
  EXPECT_NO_THROW(World::Make(shaped));
  // Restating a preset's own value is fine; changing one needs "custom".
  EXPECT_NO_THROW(World::Make(ReadText("[rewards]\npreset = \"paper\"\noverlap = -0.5\n")));
  ExpectContains(ReadError("[rewards]\noverlap = -1\n"),
                 {"rewards.overlap = -1 differs from preset 'paper' (-0.5)", "\"custom\""});
  ExpectContains(ReadError("[rewards]\npreset = \"shaped\"\nnew_cell = 0\n"),
                 {"rewards.new_cell = 0 differs from preset 'shaped' (1)"});
  const ScenarioConfig custom = ReadText("[rewards]\npreset = \"custom\"\noverlap = -1\n");
  EXPECT_EQ(custom.rewards.overlap, -1.0);
  EXPECT_EQ(custom.rewards.collision, -1.5);  // the paper's values are the custom defaults
  EXPECT_NO_THROW(World::Make(custom));
  EXPECT_THROW(RewardPreset("custom"), InputError);
  EXPECT_THROW(RewardPreset("nope"), InputError);
  EXPECT_EQ(RewardPreset("paper").overlap_last, -0.9);
}

TEST(ScenarioConfig, FaultSpecValidation) {
  ExpectContains(ReadError("[[faults.failure]]\nuav = 0\n"),
                 {"faults.failure[0]: set exactly one of at_step and after_cells"});
  ExpectContains(ReadError("[[faults.failure]]\nuav = 0\nat_step = 2\nafter_cells = 1\n"),
                 {"faults.failure[0]: set exactly one"});
  ExpectContains(ReadError("[[faults.comm_loss]]\nuav = 0\nstart_step = 5\nend_step = 5\n"),
                 {"faults.comm_loss[0]: end_step = 5 must exceed start_step = 5"});
  ExpectContains(
      ReadError("[faults]\nrandom_comm_loss_min_steps = 4\nrandom_comm_loss_max_steps = 2\n"),
      {"random_comm_loss_min_steps = 4 exceeds", "random_comm_loss_max_steps = 2"});
  ExpectContains(ReadError("[[faults.failure]]\nuav = 8\nat_step = 1\n"),
                 {"faults.failure[0].uav = 8 is out of range [0, 7]"});
  ExpectContains(ReadError("[[faults.comm_loss]]\nuav = 5\nstart_step = 0\nend_step = 1\n"),
                 {"faults.comm_loss[0].uav = 5 but the fleet has 2 UAVs"});
  ExpectContains(ReadError("[[faults.failure]]\nuav = 0\nat_step = -2\n"),
                 {"faults.failure[0].at_step = -2 is out of range [-1,"});
  EXPECT_EQ(ReadError("[[faults.failure]]\nuav = 1\nafter_cells = 0\n"), "no error");
}

TEST(ScenarioConfig, FleetStartsErrors) {
  ExpectContains(ReadError("[fleet]\nuavs = 3\nstarts = [[0, 0], [1, 1]]\n"),
                 {"fleet.starts has 2 cells but fleet.uavs = 3"});
  ExpectContains(ReadError("[fleet]\nstarts = [[0, 0], [5, 1]]\n"),
                 {"fleet.starts[1] = [5, 1] lies outside the 5x5 grid"});
  ExpectContains(ReadError("[fleet]\nstarts = [[2, 2], [2, 2]]\n"),
                 {"fleet.starts[1] repeats fleet.starts[0]"});
  const std::string map = WriteTemp("obst", ".#.\n...\n");
  ExpectContains(ReadError(fmt::format("[map]\nfile = '{}'\nobstacles = 0\n[fleet]\n"
                                       "starts = [[0, 0], [0, 1]]\n",
                                       map)),
                 {"fleet.starts[1] = [0, 1] is an obstacle"});
  ExpectContains(ReadError("[comms]\nugv_cell = [1, 9]\n"),
                 {"comms.ugv_cell = [1, 9] lies outside the 5x5 grid"});
  ExpectContains(ReadError("[comms]\nugv_cell = [1]\n"), {"comms.ugv_cell must be [row, col]"});
  ExpectContains(ReadError("[comms]\nugv_path = [[0, 0], [7, 0]]\n"),
                 {"comms.ugv_path[1] = [7, 0] lies outside"});
  ExpectContains(ReadError("[map]\nobstacles = 24\n"), {"map.obstacles = 24 does not fit"});
  ExpectContains(
      ReadError(fmt::format("[map]\nfile = '{}'\nobstacles = 0\n[fleet]\nuavs = 6\n", map)),
      {"6 UAVs need 6 free cells, the map has 5"});
}

TEST(ScenarioConfig, AreaTooLargeForTheGrid) {
  ExpectContains(ReadError("[area]\nwidth_m = 1e7\ncell_m = 1\n"), {"max 4096"});
}

TEST(Presets, PaperSmallAndLargeBuild) {
  const ScenarioConfig small = PresetConfig("paper-small");
  auto ws = World::Make(small);
  EXPECT_EQ(ws->rows(), 5);
  EXPECT_EQ(ws->cols(), 5);
  EXPECT_EQ(ws->num_uavs(), 2);
  EXPECT_EQ(small.map.obstacles, 1);
  EXPECT_EQ(small.rewards.preset, "paper");
  EXPECT_DOUBLE_EQ(ws->dt_s(), 10.0);
  EXPECT_EQ(ws->max_steps(), 180);
  Env es(ws);
  es.Reset(0);
  EXPECT_EQ(es.truth().CountFree(), 24);
  EXPECT_NE(es.pos(0), es.pos(1));

  const ScenarioConfig large = PresetConfig("paper-large");
  auto wl = World::Make(large);
  EXPECT_EQ(wl->rows(), 15);
  EXPECT_EQ(wl->cols(), 15);
  EXPECT_EQ(wl->num_uavs(), 5);
  EXPECT_EQ(large.map.obstacles, 5);
  Env el(wl);
  el.Reset(0);
  EXPECT_EQ(el.truth().CountFree(), 220);

  EXPECT_EQ(ScenarioPresets().size(), 4u);
  try {
    FindPreset("paper-medium");
    FAIL();
  } catch (const InputError& e) {
    ExpectContains(e.what(), {"unknown preset 'paper-medium'", "paper-small, paper-large"});
  }
}

TEST(Presets, FaultPresetsOfTable2AndFig15) {
  // Table 2 / Fig. 18 (paper §5.7.2): 5 x 5, 2 UAVs, UAV 2 (index 1) out of contact three
  // times; Fig. 15-17 (§5.7.1): 3 UAVs, UAV 3 fails after 3 cells, UAV 2 after 8.
  const ScenarioConfig t2 = PresetConfig("paper-table2");
  auto w2 = World::Make(t2);
  EXPECT_EQ(w2->rows(), 5);
  EXPECT_EQ(w2->num_uavs(), 2);
  EXPECT_EQ(t2.map.obstacles, 1);
  Env e2(w2);
  e2.Reset(0);
  for (int step : {2, 3, 6, 7, 10, 11}) EXPECT_TRUE(e2.InLossWindow(1, step)) << step;
  for (int step : {0, 1, 4, 5, 8, 9, 12}) EXPECT_FALSE(e2.InLossWindow(1, step)) << step;
  EXPECT_FALSE(e2.InLossWindow(0, 2));

  const ScenarioConfig f15 = PresetConfig("paper-fig15");
  auto w3 = World::Make(f15);
  EXPECT_EQ(w3->num_uavs(), 3);
  ASSERT_EQ(f15.faults.failure.size(), 2u);
  EXPECT_EQ(f15.faults.failure[0].uav, 2);
  EXPECT_EQ(f15.faults.failure[0].after_cells, 3);
  EXPECT_EQ(f15.faults.failure[1].uav, 1);
  EXPECT_EQ(f15.faults.failure[1].after_cells, 8);
}

}  // namespace
}  // namespace sert::world
