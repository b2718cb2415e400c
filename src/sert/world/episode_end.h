// The end of an episode and its metrics (DESIGN.md §2 "Episode end", "Metrics"; paper
// §3.1.2-3.1.3). An episode ends with success when every cell that needs coverage is covered,
// when no UAV is left (all failed, or some returned to the UGV), or, truncated, at the
// endurance limit. Coverage time is the end step times dt; with rules.finish_on_edge a
// successful mission adds the return leg: each alive UAV flies the shortest path it knows
// (4-neighbour, around the obstacles of its CDM) to the nearest edge cell, and the leg lasts
// as long as the longest of them. Effective coverage of UAV i (paper §3.1.3) = the cells it
// covered first, its start cell included, so the fleet's sum is the covered area.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/world/grid_map.h"
#include "sert/world/grid_search.h"
#include "sert/world/map_merge.h"
#include "sert/world/metrics.h"
#include "sert/world/sensing.h"
#include "sert/world/world.h"

namespace sert::world {

class EpisodeEnd {
 public:
  void Resize(int rows, int cols) { bfs_.Resize(rows, cols); }
  // Whether the episode ends after `step` steps; if so, fills the end-of-episode fields of
  // `m` (the UAVs at `pos`, alive = 0: gone, on `truth`, knowing `maps`).
  bool Finish(const World& world, const GridMap& truth, const Coverage& coverage, int step,
              const std::vector<uint8_t>& alive, const std::vector<Pos>& pos,
              const SharedKnowledge& maps, EpisodeMetrics& m);

 private:
  int ReturnLegSteps(const GridMap& truth, const std::vector<uint8_t>& alive,
                     const std::vector<Pos>& pos, const SharedKnowledge& maps);

  GridBfs bfs_;
};

}  // namespace sert::world
