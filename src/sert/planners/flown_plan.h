// A joint plan of the exact search (exact_search.h) as a planner flies it, shared by
// `optimal` (optimal.h) and `optimal-online` (optimal_online.h): the alive UAVs it moves (in
// index order), their cells and the env step where it starts, whether the env still follows
// it, and each UAV's move along it.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/planners/exact_search.h"
#include "sert/world/env.h"

namespace sert::planners {

class FlownPlan {
 public:
  // Starts a plan at env's step for its alive UAVs: a request with their cells, the legal-move
  // rule and the endurance left filled in (the caller adds the map, the covered cells and its
  // name); the request's positions point into this object.
  ExactRequest Begin(const world::Env& env);
  void Solved(ExactPlan plan) { plan_ = std::move(plan); }
  void Clear();

  const ExactPlan& plan() const { return plan_; }
  const std::vector<int>& uavs() const { return uavs_; }
  int start() const { return start_; }
  // Steps of the plan flown by env's step.
  int Elapsed(const world::Env& env) const { return env.step() - start_; }

  // Whether the alive UAVs of env are the plan's.
  bool SameUavs(const world::Env& env) const;
  // Whether every UAV of the plan stands where the plan puts it after `t` of its steps
  // (0 ≤ t ≤ plan().steps).
  bool WherePlanned(const world::Env& env, int t) const;
  // UAV `uav`'s place in uavs() (it must be one of them).
  size_t IndexOf(int uav) const;
  // UAV `uav`'s move at step `t` of the plan (t < plan().steps).
  world::Move MoveAt(int uav, int t) const;

 private:
  ExactPlan plan_;
  std::vector<int> uavs_;
  std::vector<world::Pos> start_positions_;
  int start_ = 0;
};

// The first legal move (up, down, left, right) in `legal`, which must hold one.
world::Move FirstLegalMove(uint8_t legal);

}  // namespace sert::planners
