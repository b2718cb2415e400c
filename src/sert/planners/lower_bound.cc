// The coverage lower bound (see lower_bound.h).
#include "sert/planners/lower_bound.h"

#include <algorithm>

#include "sert/core/error.h"
#include "sert/planners/grid_search.h"

namespace sert::planners {

CoverageBound CoverageLowerBound(const world::GridMap& truth, std::span<const world::Pos> starts,
                                 int fleet) {
  CoverageBound b;
  b.fleet = fleet > 0 ? fleet : static_cast<int>(starts.size());
  if (starts.empty()) return b;
  for (const world::Pos s : starts) {
    if (!truth.InBounds(s) || truth.Blocked(s)) {
      ThrowInput("lower bound: start [{}, {}] is not a free cell of the {}x{} map", s.row, s.col,
                 truth.rows(), truth.cols());
    }
  }
  GridBfs bfs(truth.rows(), truth.cols());
  bfs.Run(starts, FreeCells(truth));
  b.free_reachable = bfs.num_reached();
  // The search expands each distinct start once, so the sources are the first cells reached.
  for (const int k : bfs.order()) {
    if (bfs.dist_at(k) > 0) break;
    ++b.distinct_starts;
  }
  const int rest = b.free_reachable - b.distinct_starts;
  b.area_term = (rest + b.fleet - 1) / b.fleet;
  b.distance_term = bfs.max_dist();
  b.steps = std::max(b.area_term, b.distance_term);
  return b;
}

double LowerBoundGap(double time_s, double lb_s) { return lb_s > 0 ? time_s / lb_s - 1.0 : 0.0; }

}  // namespace sert::planners
