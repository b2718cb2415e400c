// Legal moves and the joint move resolution with the collision fixed point (see
// moves_and_collisions.h; DESIGN.md §2 "Moves").
#include "sert/world/moves_and_collisions.h"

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

}  // namespace sert::world
