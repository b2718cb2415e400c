// The episode's map and starts (see episode_layout.h; DESIGN.md §2 "Starts").
#include "sert/world/episode_layout.h"

#include <utility>

#include "sert/core/error.h"

namespace sert::world {

void EpisodeLayout::Draw(const World& world, Rng& rng, const std::vector<uint8_t>& flies) {
  const auto& cfg = world.config();
  Rng fixed_rng(DeriveSeed(0x5e27'0b57ULL, 3));
  const bool random_layout = cfg.map.obstacles > 0 || world.fixed_starts().empty();
  constexpr int kMaxDraws = 1000;
  for (int draw = 0; draw < kMaxDraws; ++draw) {
    DrawOnce(world, rng, fixed_rng);
    if (!random_layout || !StartsTrapped(truth_, starts_, flies, layout_scratch_)) return;
  }
  ThrowInput(
      "no start layout out of {} draws of map.obstacles = {} random obstacles and {} starts "
      "lets the UAVs leave their starts without a collision (DESIGN.md §2, Starts)",
      kMaxDraws, cfg.map.obstacles, world.fixed_starts().empty() ? "random" : "fixed");
}

void EpisodeLayout::DrawOnce(const World& world, Rng& rng, Rng& fixed_obstacle_rng) {
  const auto& cfg = world.config();
  if (world.generator() == MapGenerator::kNone) {
    truth_ = world.base_map();
  } else {
    // A fresh layout with room for the fleet and the random obstacles (a few draws at most).
    const int needed = world.num_uavs() + cfg.map.obstacles + 1;
    for (int draw = 0;; ++draw) {
      truth_ = GenerateLayout(world.generator(), world.rows(), world.cols(),
                              cfg.map.generator_density, rng, world.crop_source());
      if (truth_.CountFree() >= needed) break;
      if (draw == 100) {
        ThrowInput(
            "map.generator = \"{}\" at density {} leaves fewer than the {} free cells of {} "
            "UAVs and map.obstacles = {} on {} x {} cells in 100 draws",
            cfg.map.generator, cfg.map.generator_density, needed, world.num_uavs(),
            cfg.map.obstacles, world.rows(), world.cols());
      }
    }
  }
  const auto& fixed = world.fixed_starts();
  Rng& obstacle_rng = cfg.map.redraw_obstacles ? rng : fixed_obstacle_rng;
  truth_.AddRandomObstacles(cfg.map.obstacles, fixed, obstacle_rng);
  starts_.assign(fixed.begin(), fixed.end());
  if (starts_.empty()) {
    // Random distinct free cells (paper §5.1: "randomly positioned within the grid").
    free_scratch_.clear();
    for (int k = 0; k < world.cells(); ++k) {
      if (!truth_.BlockedAt(k)) free_scratch_.push_back(k);
    }
    for (int i = 0; i < world.num_uavs(); ++i) {
      const auto left = static_cast<uint32_t>(free_scratch_.size() - static_cast<size_t>(i));
      const size_t j = static_cast<size_t>(i) + rng.UniformInt(left);
      std::swap(free_scratch_[static_cast<size_t>(i)], free_scratch_[j]);
      starts_.push_back(truth_.At(free_scratch_[static_cast<size_t>(i)]));
    }
  }
}

}  // namespace sert::world
