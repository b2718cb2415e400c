// The layout generators (world/map_generators.h) and map.generator: every family gives one
// connected free region at every size from 8 to 40 cells a side, the same layout for the same
// stream and others for others, a density near its target, and a fresh layout per episode of
// the environment with the starts on free cells; configs that cannot work are refused.
#include "sert/world/map_generators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "sert/core/error.h"
#include "sert/world/env.h"
#include "sert/world/world.h"
#include "common/test_helpers.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

constexpr MapGenerator kDrawn[] = {MapGenerator::kRooms, MapGenerator::kOffices,
                                   MapGenerator::kShelves, MapGenerator::kBlocks,
                                   MapGenerator::kCaves};

std::string NameOf(MapGenerator g) {
  return std::string(kMapGeneratorNames[static_cast<size_t>(g)]);
}

// The free cells of `map` reached from its first free cell, 4-connected.
int Reached(const GridMap& map) {
  std::vector<uint8_t> seen(static_cast<size_t>(map.size()), 0);
  std::vector<int> queue;
  for (int k = 0; k < map.size() && queue.empty(); ++k) {
    if (!map.BlockedAt(k)) {
      queue.push_back(k);
      seen[static_cast<size_t>(k)] = 1;
    }
  }
  for (size_t h = 0; h < queue.size(); ++h) {
    for (Move m : kAllMoves) {
      const Pos q = Apply(map.At(queue[h]), m);
      if (!map.InBounds(q) || map.Blocked(q) || seen[static_cast<size_t>(map.Index(q))]) continue;
      seen[static_cast<size_t>(map.Index(q))] = 1;
      queue.push_back(map.Index(q));
    }
  }
  return static_cast<int>(queue.size());
}

double Density(const GridMap& map) {
  return 1.0 - static_cast<double>(map.CountFree()) / map.size();
}

TEST(MapGenerators, EveryFamilyGivesOneConnectedRegionAtEverySize) {
  for (MapGenerator g : kDrawn) {
    constexpr std::pair<int, int> kSizes[] = {{8, 8}, {15, 15}, {12, 30}, {40, 40}, {40, 9}};
    for (const auto& [rows, cols] : kSizes) {
      for (double d : {0.0, 0.15, 0.35}) {
        for (uint64_t seed = 1; seed <= 5; ++seed) {
          Rng rng(seed);
          const GridMap map = GenerateLayout(g, rows, cols, d, rng);
          ASSERT_EQ(map.rows(), rows);
          ASSERT_EQ(map.cols(), cols);
          ASSERT_GT(map.CountFree(), 0) << NameOf(g);
          EXPECT_EQ(Reached(map), map.CountFree())
              << NameOf(g) << " " << rows << "x" << cols << " d=" << d << "\n"
              << map.ToAscii();
          if (d == 0.0) {
            EXPECT_EQ(map.CountFree(), rows * cols) << NameOf(g);
          }
        }
      }
    }
  }
}

TEST(MapGenerators, TheStreamDecidesTheLayout) {
  for (MapGenerator g : kDrawn) {
    std::set<std::string> layouts;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      Rng a(seed), b(seed);
      const std::string one = GenerateLayout(g, 20, 20, 0.25, a).ToAscii();
      EXPECT_EQ(one, GenerateLayout(g, 20, 20, 0.25, b).ToAscii()) << NameOf(g);
      layouts.insert(one);
    }
    EXPECT_GE(layouts.size(), 3u) << NameOf(g) << ": too few different layouts";
  }
}

TEST(MapGenerators, TheDensityComesNearItsTarget) {
  // Each family's structure sets its steps (rooms of at least 2 cells, offices with their
  // corridors and walls): the mean over draws and sizes lies within 0.1 of the target, and
  // grows with it.
  for (MapGenerator g : kDrawn) {
    double last = -1;
    for (double target : {0.1, 0.2, 0.3}) {
      double sum = 0;
      int n = 0;
      for (int size : {15, 25, 40}) {
        for (uint64_t seed = 1; seed <= 10; ++seed) {
          Rng rng(100 * static_cast<uint64_t>(size) + seed);
          sum += Density(GenerateLayout(g, size, size, target, rng));
          ++n;
        }
      }
      const double mean = sum / n;
      EXPECT_NEAR(mean, target, 0.1) << NameOf(g);
      EXPECT_GE(mean, last) << NameOf(g) << " at " << target;
      last = mean;
    }
  }
}

TEST(MapGenerators, MixedDrawsEveryFamilyFromTheStream) {
  // Each mixed layout is the layout of one family drawn by the stream before it: the same
  // stream with that family's generator, after the draw, gives the same cells.
  std::set<int> families;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    Rng mixed(seed), pick(seed);
    const GridMap layout = GenerateLayout(MapGenerator::kMixed, 16, 16, 0.25, mixed);
    const auto family = static_cast<MapGenerator>(pick.UniformInt(6));
    families.insert(static_cast<int>(family));
    if (family == MapGenerator::kNone) {
      EXPECT_EQ(layout.CountFree(), 16 * 16);
    } else {
      EXPECT_EQ(layout.ToAscii(), GenerateLayout(family, 16, 16, 0.25, pick).ToAscii());
    }
    EXPECT_EQ(Reached(layout), layout.CountFree());
  }
  EXPECT_EQ(families.size(), 6u);
}

TEST(MapGenerators, ACropIsAWindowOfItsSource) {
  GridMap source(12, 14);
  Rng fill(3);
  source.AddRandomObstacles(40, {}, fill);
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed);
    const GridMap crop = GenerateLayout(MapGenerator::kCrops, 6, 7, 0, rng, &source);
    EXPECT_EQ(Reached(crop), crop.CountFree());
    // Some window of the source holds every obstacle of the crop (the crop may block more:
    // the free cells no start reaches).
    bool found = false;
    for (int r0 = 0; r0 + 6 <= 12 && !found; ++r0) {
      for (int c0 = 0; c0 + 7 <= 14 && !found; ++c0) {
        bool fits = true;
        for (int r = 0; r < 6 && fits; ++r) {
          for (int c = 0; c < 7 && fits; ++c) {
            fits = !source.Blocked(P(r0 + r, c0 + c)) || crop.Blocked(P(r, c));
          }
        }
        found = fits;
      }
    }
    EXPECT_TRUE(found) << crop.ToAscii();
  }
}

// 3 UAVs on a fresh layout of `generator` per episode, density 0.25, the default endurance.
ScenarioConfig GeneratedScenario(const std::string& generator, int side) {
  return testutil::GeneratedGrid(generator, side, 3, 0.25, ScenarioConfig{}.fleet.endurance_s);
}

TEST(MapGenerators, EachEpisodeMeetsAFreshLayoutWithTheStartsOnFreeCells) {
  for (const char* generator : {"rooms", "offices", "shelves", "blocks", "caves"}) {
    const auto world = World::Make(GeneratedScenario(generator, 16));
    EXPECT_EQ(world->generator(), ParseMapGenerator(generator));
    Env env(world);
    std::set<std::string> layouts;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      env.Reset(seed);
      layouts.insert(env.truth().ToAscii());
      for (int i = 0; i < 3; ++i) EXPECT_FALSE(env.truth().Blocked(env.pos(i))) << generator;
      Env again(world);
      again.Reset(seed);
      EXPECT_EQ(again.truth().ToAscii(), env.truth().ToAscii()) << generator;
    }
    EXPECT_GE(layouts.size(), 4u) << generator;
  }
}

TEST(MapGenerators, ConfigsThatCannotWorkAreRefused) {
  auto error_of = [](const ScenarioConfig& cfg) {
    try {
      World::Make(cfg);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ScenarioConfig with_file = GeneratedScenario("rooms", 10);
  with_file.map.file = "somewhere.map";
  EXPECT_NE(error_of(with_file).find("map.file must be empty"), std::string::npos);
  ScenarioConfig with_starts = GeneratedScenario("caves", 10);
  with_starts.fleet.starts = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_NE(error_of(with_starts).find("fleet.starts must be empty"), std::string::npos);
  EXPECT_NE(error_of(GeneratedScenario("crops", 10)).find("map.file, which is empty"),
            std::string::npos);
  ScenarioConfig big_crop = GeneratedScenario("crops", 10);
  big_crop.map.file = WriteTemp("crop_source.txt", "....\n....\n....\n");
  EXPECT_NE(error_of(big_crop).find("cuts 10 x 10 windows"), std::string::npos);
  EXPECT_THROW(ParseMapGenerator("mazes"), InputError);
}

}  // namespace
}  // namespace sert::world
