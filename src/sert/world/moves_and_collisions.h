// Moves and collisions (DESIGN.md §2 "Moves"; paper §3.1, §3.2.2): which moves a UAV may
// choose, and how the joint action of one step resolves.
//
// Legal moves: off-grid moves are masked, and moves into known obstacles when
// rules.mask_known_obstacles is set, unless that would mask every move (a UAV boxed in by
// known obstacles keeps its in-grid moves and hovers, a collision). The environment
// (Env::LegalMask, on the UAV's CDM) and the UGV's shadow of a lost UAV (fault/, on the UGV's
// broadcast CDM) use the same mask.
//
// Resolution: moves apply simultaneously. A move into an obstacle, onto the target of another
// UAV, or a swap of two UAVs is blocked (the UAV hovers, a collision); a move onto the cell of
// a blocked UAV is blocked too, to a fixed point; moves into cells being vacated succeed. A
// move off the grid, which only Env::ChooseUnmasked records, is blocked like a move into an
// obstacle.
// Failed UAVs are out of the airspace.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/world/grid_map.h"
#include "sert/world/types.h"

namespace sert::world {

// Legal moves of a UAV at `p` on a rows x cols grid as a bit mask (bit m = Move m); `known`
// is the CDM it decides on (rows * cols Cell values).
uint8_t LegalMoves(int rows, int cols, Pos p, const uint8_t* known, bool mask_known_obstacles);

// The moves chosen in one decision phase and their resolution. Buffers are sized once.
class JointMove {
 public:
  void Resize(int uavs);
  void Clear();  // a new decision phase: nobody has chosen

  bool chose(int uav) const { return chose_[static_cast<size_t>(uav)] != 0; }
  Pos pending(int uav) const { return pending_[static_cast<size_t>(uav)]; }
  void Choose(int uav, Pos target) {
    chose_[static_cast<size_t>(uav)] = 1;
    pending_[static_cast<size_t>(uav)] = target;
  }
  // A move off the grid from `here` (only Env::ChooseUnmasked asks for one): the UAV is
  // blocked and hovers, as if the grid's edge were an obstacle; its pending target is `here`.
  void ChooseOffGrid(int uav, Pos here) {
    Choose(uav, here);
    off_grid_[static_cast<size_t>(uav)] = 1;
  }
  bool off_grid(int uav) const { return off_grid_[static_cast<size_t>(uav)] != 0; }

  // Resolves the chosen moves of the alive UAVs at `pos` on the ground truth `truth`.
  void Resolve(const GridMap& truth, const std::vector<uint8_t>& alive,
               const std::vector<Pos>& pos) {
    Resolve(truth.blocked().data(), 1, truth.cols(), alive, pos);
  }
  // The same on a map of `cols` columns whose cells equal to `blocked` block a move (a model's
  // map of Cell values: fault/learned_lookahead.h).
  void Resolve(const uint8_t* cells, uint8_t blocked, int cols, const std::vector<uint8_t>& alive,
               const std::vector<Pos>& pos);
  bool blocked(int uav) const { return blocked_[static_cast<size_t>(uav)] != 0; }
  Pos target(int uav) const { return target_[static_cast<size_t>(uav)]; }

 private:
  std::vector<Pos> pending_;
  std::vector<uint8_t> chose_;
  std::vector<uint8_t> off_grid_;
  std::vector<Pos> target_;  // resolution scratch
  std::vector<uint8_t> blocked_;
};

}  // namespace sert::world
