// A joint plan of the exact search as a planner flies it (see flown_plan.h).
#include "sert/planners/flown_plan.h"

#include <algorithm>

#include "sert/core/error.h"

namespace sert::planners {

ExactRequest FlownPlan::Begin(const world::Env& env) {
  uavs_.clear();
  start_positions_.clear();
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    uavs_.push_back(i);
    start_positions_.push_back(env.pos(i));
  }
  start_ = env.step();
  plan_ = ExactPlan{};
  const auto& cfg = env.world().config();
  ExactRequest request;
  request.positions = start_positions_;
  // Env::LegalMask masks known obstacles; next to a UAV they are known when it senses.
  request.mask_obstacle_moves = cfg.rules.mask_known_obstacles && cfg.fleet.sense_radius >= 1;
  request.max_steps = env.world().max_steps() - env.step();
  return request;
}

void FlownPlan::Clear() {
  plan_ = ExactPlan{};
  uavs_.clear();
  start_positions_.clear();
  start_ = 0;
}

bool FlownPlan::SameUavs(const world::Env& env) const {
  size_t k = 0;
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    if (k == uavs_.size() || uavs_[k] != i) return false;
    ++k;
  }
  return k == uavs_.size();
}

bool FlownPlan::WherePlanned(const world::Env& env, int t) const {
  SERT_CHECK(t >= 0 && t <= plan_.steps);
  const auto n = uavs_.size();
  for (size_t j = 0; j < n; ++j) {
    const world::Pos want =
        t == 0 ? start_positions_[j] : plan_.positions[static_cast<size_t>(t - 1) * n + j];
    if (env.pos(uavs_[j]) != want) return false;
  }
  return true;
}

size_t FlownPlan::IndexOf(int uav) const {
  const auto it = std::find(uavs_.begin(), uavs_.end(), uav);
  SERT_CHECK(it != uavs_.end());
  return static_cast<size_t>(it - uavs_.begin());
}

world::Move FlownPlan::MoveAt(int uav, int t) const {
  SERT_CHECK(t >= 0 && t < plan_.steps);
  return plan_.moves[static_cast<size_t>(t) * uavs_.size() + IndexOf(uav)];
}

world::Move FirstLegalMove(uint8_t legal) {
  for (const world::Move m : world::kAllMoves) {
    if ((legal & (1u << static_cast<int>(m))) != 0) return m;
  }
  SERT_CHECK(false);
  return world::Move::kUp;
}

}  // namespace sert::planners
