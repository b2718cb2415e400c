// Shortest known path back to the UGV (see return_path.h).
#include "sert/fault/return_path.h"

#include <algorithm>

namespace sert::fault {

using world::Cell;
using world::Move;
using world::Pos;

namespace {
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

ReturnPlanner::ReturnPlanner(int rows, int cols)
    : rows_(rows),
      cols_(cols),
      dist_(static_cast<size_t>(rows * cols), -1),
      queue_(static_cast<size_t>(rows * cols), 0) {}

void ReturnPlanner::FillDistances(const uint8_t* cdm, Pos ugv) {
  std::fill(dist_.begin(), dist_.end(), -1);
  int head = 0;
  int tail = 0;
  auto seed = [&](Pos p) {
    const int k = Index(p);
    if (cdm[k] == kObstacle || dist_[static_cast<size_t>(k)] >= 0) return;
    dist_[static_cast<size_t>(k)] = 0;
    queue_[static_cast<size_t>(tail++)] = k;
  };
  if (cdm[Index(ugv)] != kObstacle) {
    seed(ugv);
  } else {
    for (Move m : world::kAllMoves) {
      const Pos q = world::Apply(ugv, m);
      if (InBounds(q)) seed(q);
    }
  }
  while (head < tail) {
    const int k = queue_[static_cast<size_t>(head++)];
    const Pos p{static_cast<int16_t>(k / cols_), static_cast<int16_t>(k % cols_)};
    for (Move m : world::kAllMoves) {
      const Pos q = world::Apply(p, m);
      if (!InBounds(q)) continue;
      const int kq = Index(q);
      if (cdm[kq] == kObstacle || dist_[static_cast<size_t>(kq)] >= 0) continue;
      dist_[static_cast<size_t>(kq)] = dist_[static_cast<size_t>(k)] + 1;
      queue_[static_cast<size_t>(tail++)] = kq;
    }
  }
}

int ReturnPlanner::Distance(const uint8_t* cdm, Pos from, Pos ugv) {
  FillDistances(cdm, ugv);
  return dist_[static_cast<size_t>(Index(from))];
}

std::optional<Move> ReturnPlanner::NextMove(const uint8_t* cdm, Pos from, Pos ugv) {
  FillDistances(cdm, ugv);
  const int d = dist_[static_cast<size_t>(Index(from))];
  if (d <= 0) return std::nullopt;
  for (Move m : world::kAllMoves) {
    const Pos q = world::Apply(from, m);
    if (InBounds(q) && dist_[static_cast<size_t>(Index(q))] == d - 1) return m;
  }
  return std::nullopt;  // unreachable: a cell at distance d has a neighbour at d - 1
}

}  // namespace sert::fault
