// Boustrophedon (lawn-mower) planner, the offline reference. With full knowledge of the true map it
// splits the free cells reachable from the starts into N strips of near-equal free area, each swept
// in snake order, and assigns strips to UAVs so that the total BFS travel from the starts to the
// strips' first cells is least (every assignment and sweep direction is tried up to 8 UAVs;
// beyond, the cheapest pair of a UAV and a strip is assigned first, in turn).
//
// Strips are consecutive runs of the snake order over the grid's rows (over its columns when
// the grid is taller than wide, so sweeps run along the longer side). A UAV flies the BFS
// path on the true map to the next cell of its strip that is not yet covered, taking a safe
// move on a shortest path (coordination.h), else giving way with a random safe move; a
// blocked move is retried next step, or half of the time a random back-off is taken. A UAV done
// with its strip takes random safe moves (seeded).
//
// Parameters: none.
#pragma once

#include <string>
#include <vector>

#include "sert/core/rng.h"
#include "sert/planners/grid_search.h"
#include "sert/world/policy.h"

namespace sert::planners {

// Splits the free cells of `truth` reachable from `starts` into `strips` runs of the snake
// order, sizes differing by at most one. Exposed for tests.
std::vector<std::vector<Pos>> SnakeStrips(const world::GridMap& truth, std::span<const Pos> starts,
                                          int strips);

// The largest fleet whose strip assignment tries every permutation.
inline constexpr int kExhaustiveAssignment = 8;

class BoustrophedonPolicy : public world::Policy {
 public:
  static constexpr int kStallSteps = 12;
  static constexpr int kMaxWander = 8;

  std::string Name() const override { return "boustrophedon"; }
  void BeginEpisode(const world::Env& env, uint64_t seed) override;
  world::Move Act(const world::Env& env, int uav) override;

  // UAV `uav`'s sweep: the cells it visits in order.
  const std::vector<Pos>& route(int uav) const { return routes_[static_cast<size_t>(uav)]; }

 private:
  struct Follower {
    size_t next = 0;        // index of the next route cell
    int field_for = -1;     // route index whose distance field `dist` holds
    std::vector<int> dist;  // BFS distances to route[field_for] on the true map
    int best = 0;           // least distance to route[field_for] reached so far
    int stalled = 0;        // steps without getting closer
    int wander = 0;         // random steps left to take
  };

  std::vector<std::vector<Pos>> routes_;
  std::vector<Follower> followers_;
  std::vector<uint8_t> truth_cells_;  // the true map as Cell values, for FallbackMove
  GridBfs bfs_;
  Rng rng_;
};

}  // namespace sert::planners
