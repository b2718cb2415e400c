// Mid-mission starts for training (DESIGN.md §4 "Mid-mission starts"; paper §5.7.1). After a
// failure the survivors fly on over a map that the whole fleet has partly covered, and a
// policy bank hands them networks trained for the smaller fleet; trained only from mission
// starts with an empty map, those networks rarely saw such a map and loop in it (fig15-17).
// With train.midmission_rate = p, each training episode starts, with probability p, from a
// map where "earlier UAVs" have covered part of the cells: 1 to 3 random walkers, each from a
// random cell to cover, step to an uncovered 4-neighbour where there is one (else to any free
// neighbour), until they have covered a uniform share in (0, train.midmission_max_fraction]
// of the cells left to cover; at least one cell is always left. The draw flows from the
// episode's seed alone, so a resumed run draws the same maps.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/train/run_config.h"
#include "sert/world/env.h"

namespace sert::train {

// Draws the cells (indices) that an episode's mid-mission start pre-covers; the buffers are
// kept between episodes so that a draw allocates nothing once they have grown.
class MidMissionStart {
 public:
  // The cells to pre-cover on `env` (just reset with `episode_seed`), empty when this episode
  // starts at the mission start; valid until the next call.
  const std::vector<int>& Draw(const TrainConfig& cfg, const world::Env& env,
                               uint64_t episode_seed);

 private:
  std::vector<int> cells_;
  std::vector<uint8_t> covered_;
  std::vector<int> open_;
  std::vector<world::Pos> walkers_;
};

}  // namespace sert::train
