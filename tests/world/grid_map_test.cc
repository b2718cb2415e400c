// Map loaders (MovingAI and ASCII), their error messages (file:line:col), the sample maps of
// maps/ and seeded random obstacles (DESIGN.md §2 "Grid").
#include <gtest/gtest.h>

#include <string>

#include "sert/world/grid_map.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

std::string MapError(std::string_view text) {
  try {
    ParseMap(text, "m.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

void ExpectError(std::string_view text, std::string_view where, std::string_view what) {
  const std::string msg = MapError(text);
  EXPECT_EQ(msg.rfind(std::string(where), 0), 0u) << "message: " << msg;
  EXPECT_NE(msg.find(std::string(what)), std::string::npos) << "message: " << msg;
}

TEST(GridMap, SharedMapsLoadWithTheirSizes) {
  struct Case {
    const char* file;
    int rows, cols, free;
  };
  const Case cases[] = {
      {"AR0205SR.map", 220, 220, 13088},  {"floor_medium.map", 40, 40, 1296},
      {"floor_small.map", 20, 10, 184},   {"real.map", 10, 6, 46},
      {"terrain_small.map", 20, 20, 320},
  };
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SERT_MAPS_DIR)) {
    if (entry.path().extension() == ".map") ++seen;
  }
  EXPECT_EQ(seen, 5) << "a map was added to maps/: add it here";
  for (const Case& c : cases) {
    const GridMap map = LoadMap(std::string(SERT_MAPS_DIR "/") + c.file);
    EXPECT_EQ(map.rows(), c.rows) << c.file;
    EXPECT_EQ(map.cols(), c.cols) << c.file;
    EXPECT_EQ(map.CountFree(), c.free) << c.file;
    EXPECT_TRUE(map.starts().empty());
  }
  // real.map starts "..@@..": row 0, columns 2-3 blocked.
  const GridMap real = LoadMap(SERT_MAPS_DIR "/real.map");
  EXPECT_FALSE(real.Blocked(P(0, 1)));
  EXPECT_TRUE(real.Blocked(P(0, 2)));
  EXPECT_TRUE(real.Blocked(P(0, 3)));
  EXPECT_FALSE(real.Blocked(P(0, 4)));
}

TEST(GridMap, SharedMapsBuildWorldsAndEpisodes) {
  for (const char* file :
       {"AR0205SR.map", "floor_medium.map", "floor_small.map", "real.map", "terrain_small.map"}) {
    ScenarioConfig cfg;
    cfg.map.file = std::string(SERT_MAPS_DIR "/") + file;
    cfg.map.obstacles = 0;
    cfg.fleet.uavs = 3;
    auto world = World::Make(cfg);
    Env env(world);
    env.Reset(3);
    for (int i = 0; i < 3; ++i) EXPECT_FALSE(env.truth().Blocked(env.pos(i))) << file;
    EXPECT_EQ(env.metrics().cells_to_cover + env.metrics().unreachable_cells,
              world->base_map().CountFree())
        << file;
    Rng rng(1);
    for (int k = 0; k < 20 && !env.done(); ++k) {
      for (int i = 0; i < 3; ++i) env.Choose(i, RandomLegal(env, i, rng));
      env.Step();
    }
  }
}

TEST(GridMap, MovingAiCells) {
  const GridMap map = ParseMap("type octile\nheight 2\nwidth 4\nmap\n.G@O\nTWS.\n", "m");
  EXPECT_EQ(map.rows(), 2);
  EXPECT_EQ(map.cols(), 4);
  EXPECT_EQ(map.ToAscii(), "..##\n###.\n");
  EXPECT_EQ(map.CountFree(), 3);
}

TEST(GridMap, MovingAiWithCrLfAndWithoutTheLastNewline) {
  const GridMap map = ParseMap("type octile\r\nheight 2\r\nwidth 2\r\nmap\r\n.@\r\n@.", "m");
  EXPECT_EQ(map.ToAscii(), ".#\n#.\n");
}

TEST(GridMap, AsciiWithStarts) {
  const GridMap map = ParseMap("U..\n.#U\n...\n", "m");
  EXPECT_EQ(map.rows(), 3);
  EXPECT_EQ(map.cols(), 3);
  ASSERT_EQ(map.starts().size(), 2u);
  EXPECT_EQ(map.starts()[0], P(0, 0));
  EXPECT_EQ(map.starts()[1], P(1, 2));
  EXPECT_FALSE(map.Blocked(P(0, 0)));  // a start cell is free
  EXPECT_TRUE(map.Blocked(P(1, 1)));
  EXPECT_EQ(map.ToAscii(), "U..\n.#U\n...\n");
}

TEST(GridMap, StartsInTheMapFixTheFleet) {
  ScenarioConfig cfg;
  cfg.map.file = WriteTemp("starts", "..U\n.#.\nU..\nU..\n");
  cfg.map.obstacles = 0;
  cfg.fleet.uavs = 5;  // overridden by the map
  auto world = World::Make(cfg);
  EXPECT_EQ(world->num_uavs(), 3);
  EXPECT_EQ(world->fixed_starts(), std::vector<Pos>({P(0, 2), P(2, 0), P(3, 0)}));
  Env env(world);
  env.Reset(1);
  env.Reset(99);  // the same starts every episode
  EXPECT_EQ(env.pos(0), P(0, 2));
  EXPECT_EQ(env.pos(1), P(2, 0));
  EXPECT_EQ(env.pos(2), P(3, 0));

  cfg.map.file = WriteTemp("many", std::string(65, 'U') + "\n");
  try {
    World::Make(cfg);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("marks 65 start cells"), std::string::npos) << e.what();
  }
}

TEST(GridMap, AsciiErrorsNameFileLineColumn) {
  ExpectError("..x\n...\n", "m.txt:1:3:", "unknown cell 'x'");
  ExpectError("...\n.#.\n..@\n", "m.txt:3:3:", "unknown cell '@'");
  ExpectError("...\n..\n...\n", "m.txt:2:3:", "row has 2 cells, the first row has 3");
  ExpectError("...\n....\n", "m.txt:2:4:", "row has 4 cells");
  ExpectError("", "m.txt:1:1:", "empty map");
  ExpectError("\n\n", "m.txt:1:1:", "empty map");
  ExpectError("\n...\n", "m.txt:1:1:", "empty first row");
}

TEST(GridMap, AsciiTooLargeNamesWhere) {
  const std::string wide(4097, '.');
  ExpectError(wide + "\n", "m.txt:1:4097:", "exceeds the maximum side 4096");
}

TEST(GridMap, MovingAiErrorsNameFileLineColumn) {
  const std::string ok_head = "type octile\nheight 2\nwidth 3\nmap\n";
  ExpectError("type octile\nheight x\nwidth 3\nmap\n...\n",
              "m.txt:2:8:", "'height' must be an integer");
  ExpectError("type octile\nheigth 2\nwidth 3\nmap\n...\n...\n",
              "m.txt:2:1:", "expected 'height N'");
  ExpectError("type octile\nheight 2\nwidth 0\nmap\n...\n...\n",
              "m.txt:3:7:", "'width' must be an integer in [1, 4096]");
  ExpectError("type octile\nheight 2\nwidth 3\nmaps\n...\n...\n", "m.txt:4:1:", "expected 'map'");
  ExpectError("typeoctile\nheight 2\nwidth 3\nmap\n...\n...\n",
              "m.txt:1:1:", "expected 'type NAME'");
  ExpectError("type octile\nheight 2\n", "m.txt:3:1:", "truncated MovingAI header");
  ExpectError(ok_head + "...\n", "m.txt:6:1:", "the map ends after 1 rows, header says height 2");
  ExpectError(ok_head + "...\n...\n...\n", "m.txt:7:1:", "extra row");
  ExpectError(ok_head + "...\n.x.\n", "m.txt:6:2:", "unknown MovingAI cell 'x'");
  ExpectError(ok_head + "...\n..\n", "m.txt:6:3:", "row has 2 cells, header says width 3");
  ExpectError(ok_head + "....\n...\n", "m.txt:5:4:", "row has 4 cells");
}

TEST(GridMap, LoadErrorsNameThePath) {
  const std::string path = WriteTemp("bad", "..\n.?\n");
  try {
    LoadMap(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2:2:", 0), 0u) << e.what();
  }
  try {
    LoadMap("/nonexistent/x.map");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read '/nonexistent/x.map'"), std::string::npos)
        << e.what();
  }
  ScenarioConfig cfg;
  cfg.map.file = path;
  try {
    World::Make(cfg);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2:2:", 0), 0u) << e.what();
  }
}

TEST(GridMap, RelativeMapPathResolvesAgainstTheBaseDir) {
  ScenarioConfig cfg;
  cfg.map.file = "maps/real.map";
  cfg.map.obstacles = 0;
  auto world = World::Make(cfg, SERT_SOURCE_DIR);
  EXPECT_EQ(world->rows(), 10);
  EXPECT_EQ(world->cols(), 6);
}

TEST(GridMap, RandomObstaclesAreSeededAndAvoidKeepFree) {
  GridMap a(5, 5);
  GridMap b(5, 5);
  Rng ra(42);
  Rng rb(42);
  const std::vector<Pos> keep = {P(0, 0), P(4, 4)};
  a.AddRandomObstacles(20, keep, ra);
  b.AddRandomObstacles(20, keep, rb);
  EXPECT_EQ(a.ToAscii(), b.ToAscii());
  EXPECT_EQ(a.CountFree(), 5);
  EXPECT_FALSE(a.Blocked(P(0, 0)));
  EXPECT_FALSE(a.Blocked(P(4, 4)));
  GridMap c(5, 5);
  Rng rc(43);
  c.AddRandomObstacles(5, {}, rc);
  GridMap d(5, 5);
  Rng rd(44);
  d.AddRandomObstacles(5, {}, rd);
  EXPECT_EQ(c.CountFree(), 20);
  EXPECT_NE(c.ToAscii(), d.ToAscii());
  EXPECT_THROW(a.AddRandomObstacles(4, keep, ra), InputError);  // only 3 cells remain
}

TEST(GridMap, EpisodeObstaclesRedrawOrStay) {
  ScenarioConfig cfg = PresetConfig("paper-large");
  Env env(World::Make(cfg));
  env.Reset(1);
  const std::string first = env.truth().ToAscii();
  EXPECT_EQ(env.truth().CountFree(), 225 - 5);
  env.Reset(1);
  EXPECT_EQ(env.truth().ToAscii(), first);
  env.Reset(2);
  EXPECT_NE(env.truth().ToAscii(), first);
  cfg.map.redraw_obstacles = false;
  Env fixed(World::Make(cfg));
  fixed.Reset(1);
  const std::string layout = fixed.truth().ToAscii();
  fixed.Reset(2);
  EXPECT_EQ(fixed.truth().ToAscii(), layout);
  EXPECT_NE(fixed.starts(), std::vector<Pos>());
}

TEST(GridMap, FixedStartsAreNeverCoveredByRandomObstacles) {
  ScenarioConfig cfg;  // 5 x 5
  cfg.map.obstacles = 23;
  cfg.fleet.starts = {{0, 0}, {4, 4}};
  auto world = World::Make(cfg);
  Env env(world);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env.Reset(seed);
    EXPECT_FALSE(env.truth().Blocked(P(0, 0)));
    EXPECT_FALSE(env.truth().Blocked(P(4, 4)));
    EXPECT_EQ(env.truth().CountFree(), 2);
  }
  cfg.map.obstacles = 24;
  EXPECT_THROW(World::Make(cfg), InputError);
}

}  // namespace
}  // namespace sert::world
