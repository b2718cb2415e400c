// The coverage lower bound of DESIGN.md §2. A fleet of k UAVs starting on cells S must cover
// the F free cells reachable from S; each step covers at most one new cell per UAV, and the
// farthest cell needs at least its BFS distance from the nearest start:
//
//   LB = max(ceil((F - |S_distinct|) / k), max_v min_i d(s_i, v))   [steps]
//
// Distances are BFS over the true map's free cells, so the bound holds with full knowledge
// and therefore for the online problem too. In seconds it is LB * dt; the gap of an episode
// that took T seconds is T / (LB * dt) - 1 (0 where LB = 0).
#pragma once

#include <span>

#include "sert/world/grid_map.h"
#include "sert/world/types.h"

namespace sert::planners {

struct CoverageBound {
  int free_reachable = 0;   // F: free cells reachable from a start (starts included)
  int distinct_starts = 0;  // |S_distinct|
  int fleet = 0;            // k
  int area_term = 0;        // ceil((F - |S_distinct|) / k)
  int distance_term = 0;    // max_v min_i d(s_i, v)
  int steps = 0;            // LB = max of the two terms
};

// The bound for `fleet` UAVs starting on `starts` (free cells of `truth`). `fleet` defaults
// to the number of starts.
CoverageBound CoverageLowerBound(const world::GridMap& truth, std::span<const world::Pos> starts,
                                 int fleet = 0);

// T / (LB * dt) - 1, or 0 where the bound is 0.
double LowerBoundGap(double time_s, double lb_s);

}  // namespace sert::planners
