// The way home of a UAV lost longer than faults.max_loss_s (paper §4.5.2: "the lost UAV will
// go back to the UGV"; DESIGN.md §5): the next move on a shortest 4-neighbour path to the UGV
// over the cells its own CDM does not mark as obstacles (unknown cells count as free; an
// unseen obstacle blocks a step, is sensed, and the next query routes around it). The goal
// is the UGV's cell, or its free neighbours when the CDM marks that cell an obstacle (the
// UAV docks beside it, Env::AtUgv). Ties between equally short moves go to the lowest move
// index. The search is world/grid_search.h's; buffers are sized once, so a query allocates
// nothing.
#pragma once

#include <cstdint>
#include <optional>

#include "sert/world/grid_search.h"
#include "sert/world/types.h"

namespace sert::fault {

class ReturnPlanner {
 public:
  ReturnPlanner(int rows, int cols);

  // Steps of a shortest known path from `from` to the UGV at `ugv` (-1: no known path).
  int Distance(const uint8_t* cdm, world::Pos from, world::Pos ugv);
  // The first move of such a path; nullopt when already there or no known path exists.
  std::optional<world::Move> NextMove(const uint8_t* cdm, world::Pos from, world::Pos ugv);

 private:
  void FillDistances(const uint8_t* cdm, world::Pos ugv);  // BFS from the goal cells
  bool InBounds(world::Pos p) const {
    return p.row >= 0 && p.row < rows_ && p.col >= 0 && p.col < cols_;
  }
  int Index(world::Pos p) const { return p.row * cols_ + p.col; }

  int rows_;
  int cols_;
  world::GridBfs bfs_;
};

}  // namespace sert::fault
