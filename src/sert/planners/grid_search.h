// Breadth-first search on the grid, under the planners' names: the one grid search lives in
// world/grid_search.h (the environment, the planners, the lower bound and the return path
// share it; DESIGN.md §2 moves).
#pragma once

#include "sert/world/grid_search.h"

namespace sert::planners {

using world::GridMap;
using world::Move;
using world::Pos;

using world::BfsDistances;
using world::FreeCells;
using world::GridBfs;
using world::kUnreached;
using world::MoveBetween;
using world::ShortestPath;

}  // namespace sert::planners
