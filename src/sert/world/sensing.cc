// Coverage and obstacle sensing (see sensing.h; DESIGN.md §2).
#include "sert/world/sensing.h"

#include <algorithm>

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

void SenseAround(const GridMap& truth, int radius, Pos p, uint8_t* mine, uint8_t* self,
                 uint8_t* flags) {
  const int here = truth.Index(p);
  mine[here] = std::max(mine[here], kCovered);
  self[here] = std::max(self[here], kCovered);
  if (flags != nullptr) flags[here] = 0;  // seen for real
  const int rows = truth.rows();
  const int cols = truth.cols();
  const int r0 = std::max(0, p.row - radius);
  const int r1 = std::min(rows - 1, p.row + radius);
  const int c0 = std::max(0, p.col - radius);
  const int c1 = std::min(cols - 1, p.col + radius);
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      const int k = row * cols + col;
      if (truth.BlockedAt(k)) {
        mine[k] = kObstacle;
        self[k] = kObstacle;
        if (flags != nullptr) flags[k] = 0;
      }
    }
  }
}

void SenseObstacle(int cell, uint8_t* mine, uint8_t* self, uint8_t* flags) {
  mine[cell] = kObstacle;
  self[cell] = kObstacle;
  if (flags != nullptr) flags[cell] = 0;
}

void Coverage::Resize(int rows, int cols) {
  const auto cells = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  covered_.assign(cells, 0);
  to_cover_.assign(cells, 0);
  bfs_.Resize(rows, cols);
}

void Coverage::Begin(const GridMap& truth, std::span<const Pos> starts) {
  bfs_.Run(starts, FreeCells(truth));
  for (size_t k = 0; k < to_cover_.size(); ++k) {
    to_cover_[k] = bfs_.dist_at(static_cast<int>(k)) != kUnreached ? 1 : 0;
  }
  to_cover_count_ = bfs_.num_reached();
  std::fill(covered_.begin(), covered_.end(), 0);
  count_ = 0;
}

}  // namespace sert::world
