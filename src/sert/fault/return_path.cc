// Shortest known path back to the UGV (see return_path.h).
#include "sert/fault/return_path.h"

#include <span>

namespace sert::fault {

using world::Cell;
using world::Move;
using world::Pos;

namespace {
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

ReturnPlanner::ReturnPlanner(int rows, int cols) : rows_(rows), cols_(cols), bfs_(rows, cols) {}

void ReturnPlanner::FillDistances(const uint8_t* cdm, Pos ugv) {
  // From the goal cells: the UGV's cell, or its neighbours the CDM does not mark obstacles.
  Pos goals[world::kNumMoves];
  int count = 0;
  if (cdm[Index(ugv)] != kObstacle) {
    goals[count++] = ugv;
  } else {
    for (Move m : world::kAllMoves) {
      const Pos q = world::Apply(ugv, m);
      if (InBounds(q) && cdm[Index(q)] != kObstacle) goals[count++] = q;
    }
  }
  bfs_.Run(std::span<const Pos>(goals, static_cast<size_t>(count)),
           [cdm](int /*from*/, int to) { return cdm[to] != kObstacle; });
}

int ReturnPlanner::Distance(const uint8_t* cdm, Pos from, Pos ugv) {
  FillDistances(cdm, ugv);
  return bfs_.dist(from);
}

std::optional<Move> ReturnPlanner::NextMove(const uint8_t* cdm, Pos from, Pos ugv) {
  FillDistances(cdm, ugv);
  const int d = bfs_.dist(from);
  if (d <= 0) return std::nullopt;
  for (Move m : world::kAllMoves) {
    const Pos q = world::Apply(from, m);
    if (InBounds(q) && bfs_.dist(q) == d - 1) return m;
  }
  return std::nullopt;  // unreachable: a cell at distance d has a neighbour at d - 1
}

}  // namespace sert::fault
