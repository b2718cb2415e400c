// The layout of one episode (DESIGN.md §2 "Grid", "Starts"; paper §5.1-5.2): the ground-truth
// map, the base map with map.obstacles random single-cell obstacles, and the starts, fixed
// or random distinct free cells ("randomly positioned within the grid"). Random obstacles are
// drawn from the episode's stream when map.redraw_obstacles is set, else from a stream that
// ignores the seed, so every episode of every run sees the same ones. A random layout that is
// trapped (start_layout.h) is drawn again from the same streams; the first draw, when it is
// not trapped, is the episode's.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/grid_map.h"
#include "sert/world/start_layout.h"
#include "sert/world/world.h"

namespace sert::world {

class EpisodeLayout {
 public:
  // Draws the layout from `rng`; `flies[i] == 0` marks a UAV that fails before its first move
  // (faults.h). Throws InputError when no draw of kMaxDraws lets the UAVs leave their starts.
  void Draw(const World& world, Rng& rng, const std::vector<uint8_t>& flies);

  const GridMap& truth() const { return truth_; }
  const std::vector<Pos>& starts() const { return starts_; }

 private:
  void DrawOnce(const World& world, Rng& rng, Rng& fixed_obstacle_rng);

  GridMap truth_;
  std::vector<Pos> starts_;
  std::vector<int> free_scratch_;
  StartLayoutScratch layout_scratch_;
};

}  // namespace sert::world
