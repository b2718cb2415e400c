// Legal moves and the joint move resolution with the collision fixed point (see
// moves_and_collisions.h; DESIGN.md §2 "Moves").
#include "sert/world/moves_and_collisions.h"

#include <algorithm>

namespace sert::world {

namespace {
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

uint8_t LegalMoves(int rows, int cols, Pos p, const uint8_t* known, bool mask_known_obstacles) {
  uint8_t mask = 0;
  uint8_t in_grid = 0;
  for (Move m : kAllMoves) {
    const Pos q = Apply(p, m);
    if (q.row < 0 || q.row >= rows || q.col < 0 || q.col >= cols) continue;
    const auto bit = static_cast<uint8_t>(1u << static_cast<int>(m));
    in_grid |= bit;
    if (mask_known_obstacles && known[q.row * cols + q.col] == kObstacle) continue;
    mask |= bit;
  }
  // Every alive UAV must have a move, or the step could never be taken.
  return mask != 0 ? mask : in_grid;
}

void JointMove::Resize(int uavs) {
  const auto n = static_cast<size_t>(uavs);
  pending_.assign(n, kNoPos);
  chose_.assign(n, 0);
  off_grid_.assign(n, 0);
  target_.assign(n, kNoPos);
  blocked_.assign(n, 0);
}

void JointMove::Clear() {
  std::fill(chose_.begin(), chose_.end(), 0);
  std::fill(off_grid_.begin(), off_grid_.end(), 0);
  std::fill(pending_.begin(), pending_.end(), kNoPos);
}

void JointMove::Resolve(const uint8_t* cells, uint8_t blocked, int cols,
                        const std::vector<uint8_t>& alive, const std::vector<Pos>& pos) {
  const int n = static_cast<int>(alive.size());
  // Targets of alive UAVs; failed UAVs are out of the airspace.
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    blocked_[u] = 0;
    if (alive[u] == 0) continue;
    target_[u] = pending_[u];
    if (off_grid_[u] != 0 || cells[target_[u].row * cols + target_[u].col] == blocked) {
      blocked_[u] = 1;
    }
  }
  // Same target or swap: both blocked.
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive[u] == 0) continue;
    for (int j = i + 1; j < n; ++j) {
      const auto v = static_cast<size_t>(j);
      if (alive[v] == 0) continue;
      const bool same = target_[u] == target_[v];
      const bool swap = target_[u] == pos[v] && target_[v] == pos[u];
      if (same || swap) blocked_[u] = blocked_[v] = 1;
    }
  }
  // A move onto the cell of a UAV that stays (blocked) is blocked too, to a fixed point.
  bool changed = true;
  while (changed) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      const auto u = static_cast<size_t>(i);
      if (alive[u] == 0 || blocked_[u] != 0) continue;
      for (int j = 0; j < n; ++j) {
        const auto v = static_cast<size_t>(j);
        if (j == i || alive[v] == 0 || blocked_[v] == 0) continue;
        if (target_[u] == pos[v]) {
          blocked_[u] = 1;
          changed = true;
          break;
        }
      }
    }
  }
}

}  // namespace sert::world
