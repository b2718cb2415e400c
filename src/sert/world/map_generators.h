// Layout generators (beyond the paper, whose maps are open areas with a few random obstacles):
// a fresh obstacle layout per episode, drawn from the episode's stream, for training and
// testing on families of maps instead of one. `map.generator` picks the family, the grid is the
// [area]'s (or, for "crops", a window of map.file of the [area]'s size), and
// `map.generator_density` the share of blocked cells the family aims at (0 to 0.35; the result
// is near it, not equal: each family's structure sets its steps):
//   rooms    recursive division into rooms by one-cell walls, a door in each wall (two in long
//            ones); smaller rooms for a higher density
//   offices  bands of offices back to back between corridors, each office with a door onto
//            its corridor; wider corridors for a lower density (grids of 7 rows or more)
//   shelves  a warehouse: runs of shelves (one cell deep) with aisles between the rows and
//            cross aisles between the runs, a free margin around
//   blocks   a city: rectangular buildings of random size on lots of a street grid
//   caves    cellular automata (random fill, then four rounds of the 4-5 rule): terrain
//   crops    a random window of a sample map (map.file), e.g. a crop of AR0205SR
//   mixed    each layout from one of rooms, offices, shelves, blocks, caves or the open grid,
//            drawn uniformly from the stream (a family of families, for training)
// Every family keeps only the largest 4-connected region of free cells (the rest is blocked),
// so every free cell is reachable from any start. Starts are drawn on free cells afterwards
// (episode_layout.h). Deterministic given the stream.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "sert/core/rng.h"
#include "sert/world/grid_map.h"

namespace sert::world {

enum class MapGenerator { kNone, kRooms, kOffices, kShelves, kBlocks, kCaves, kCrops, kMixed };

// The spellings of map.generator, in enum order; the config's choices (scenario.h).
inline constexpr std::array<std::string_view, 8> kMapGeneratorNames = {
    "none", "rooms", "offices", "shelves", "blocks", "caves", "crops", "mixed"};
MapGenerator ParseMapGenerator(const std::string& name);

// One layout of `rows` x `cols` cells of family `kind` (not kNone) at about `density` blocked
// cells. `source` is the map a crop is cut from (kCrops only; at least rows x cols).
GridMap GenerateLayout(MapGenerator kind, int rows, int cols, double density, Rng& rng,
                       const GridMap* source = nullptr);

// Blocks every free cell outside the largest 4-connected region of free cells (ties: the one
// met first in row-major order); returns the number of free cells left.
int KeepLargestFreeRegion(GridMap& map);

}  // namespace sert::world
