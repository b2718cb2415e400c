// The loop guard of greedy execution (see loop_guard.h).
#include "sert/fault/loop_guard.h"

#include <algorithm>

#include "sert/core/error.h"

namespace sert::fault {

using world::Move;
using world::Pos;

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(world::Cell::kCovered);
}  // namespace

void LoopGuard::Reset(int uavs, int rows, int cols) {
  SERT_CHECK(uavs > 0 && uavs <= world::kMaxUavs && rows > 0 && cols > 0);
  rows_ = rows;
  cols_ = cols;
  cells_ = rows * cols;
  visits_.assign(static_cast<size_t>(uavs) * static_cast<size_t>(cells_), 0);
  track_.fill(Track{});
  overrides_ = 0;
}

Move LoopGuard::Choose(int uav, const world::LocalView& view, const QRow& values, uint8_t legal) {
  SERT_CHECK(view.rows == rows_ && view.cols == cols_ && legal != 0);
  Track& t = track_[static_cast<size_t>(uav)];
  const int covered = static_cast<int>(std::count(view.cdm, view.cdm + cells_, kCovered));
  if (covered != t.covered) {
    // The CDM changed: a fresh count.
    std::fill_n(&visits_[Row(uav)], cells_, 0);
    t.covered = covered;
  } else if (t.target.Valid() && t.target != view.self) {
    uint16_t& v = Visits(uav, t.target);  // the move did not get there
    if (v < UINT16_MAX) ++v;
  }
  uint16_t& here = Visits(uav, view.self);
  if (here < UINT16_MAX) ++here;

  const Move greedy = GreedyMove(values, legal);
  Move pick = greedy;
  if (Visits(uav, world::Apply(view.self, greedy)) > 0) {
    int best = -1;
    uint16_t best_visits = 0;
    for (int a = 0; a < world::kNumMoves; ++a) {
      if ((legal >> a & 1) == 0) continue;
      const Pos to = world::Apply(view.self, static_cast<Move>(a));
      SERT_CHECK(to.row >= 0 && to.row < rows_ && to.col >= 0 && to.col < cols_);
      const uint16_t v = Visits(uav, to);
      const auto k = static_cast<size_t>(a);
      if (best < 0 || v < best_visits ||
          (v == best_visits && values[k] > values[static_cast<size_t>(best)])) {
        best = a;
        best_visits = v;
      }
    }
    pick = static_cast<Move>(best);
    if (pick != greedy) ++overrides_;
  }
  t.target = world::Apply(view.self, pick);
  return pick;
}

}  // namespace sert::fault
