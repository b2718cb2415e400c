// Coverage and sensing (DESIGN.md §2 "Cell values", "Obstacles"; paper §3.1.1-3.1.2). A UAV covers
// the cell it stands on; it senses the obstacles within sense_radius (Chebyshev) and writes
// them, with its own cell as covered, into its CDM (merged with what it hears) and its own
// map (never merged, the MADQN observation). A move into an obstacle teaches the UAV that
// obstacle, as sensing would. Sensing a cell for real clears the cell's prediction flag
// (prediction_layer.h; null when the layer is off).
//
// Coverage on the ground truth: the cells that need it are the free cells reachable from a
// start (4-neighbour, grid_search.h); the episode succeeds when each is covered.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sert/world/grid_map.h"
#include "sert/world/grid_search.h"
#include "sert/world/types.h"

namespace sert::world {

// Senses around `p`: its cell covered, obstacles within `radius` marked in both maps.
void SenseAround(const GridMap& truth, int radius, Pos p, uint8_t* cdm, uint8_t* self_cdm,
                 uint8_t* pred_flags);
// The UAV flew into the obstacle at cell index `cell` and learns it.
void SenseObstacle(int cell, uint8_t* cdm, uint8_t* self_cdm, uint8_t* pred_flags);

class Coverage {
 public:
  void Resize(int rows, int cols);
  // A new episode on `truth` from `starts`: nothing covered, the cells to cover found.
  void Begin(const GridMap& truth, std::span<const Pos> starts);
  // Covers cell `index`; true when it was not covered before.
  bool Cover(int index) {
    uint8_t& c = covered_[static_cast<size_t>(index)];
    if (c != 0) return false;
    c = 1;
    ++count_;
    return true;
  }
  bool covered(int index) const { return covered_[static_cast<size_t>(index)] != 0; }
  bool needs_cover(int index) const { return to_cover_[static_cast<size_t>(index)] != 0; }
  int count() const { return count_; }              // covered cells
  int to_cover() const { return to_cover_count_; }  // cells that need coverage
  bool complete() const { return count_ >= to_cover_count_; }
  // Covered share of the cells to cover (1 where there are none), the coverage curve's point.
  float Fraction() const {
    return to_cover_count_ > 0 ? static_cast<float>(count_) / static_cast<float>(to_cover_count_)
                               : 1.0f;
  }

 private:
  std::vector<uint8_t> covered_;
  std::vector<uint8_t> to_cover_;
  int count_ = 0;
  int to_cover_count_ = 0;
  GridBfs bfs_;
};

}  // namespace sert::world
