// Greedy frontier planner (see greedy.h).
#include "sert/planners/greedy.h"

#include <algorithm>

#include "sert/planners/coordination.h"

namespace sert::planners {

using world::Cell;
using world::Env;
using world::kNoPos;

namespace {
constexpr auto kUncovered = static_cast<uint8_t>(Cell::kUncovered);
constexpr auto kObstacle = static_cast<uint8_t>(Cell::kObstacle);

}  // namespace

void GreedyPolicy::BeginEpisode(const Env& env, uint64_t seed) {
  bfs_.Resize(env.rows(), env.cols());
  rng_.Seed(seed);
  goals_.assign(static_cast<size_t>(env.num_uavs()), kNoPos);
  goals_step_ = -1;
}

world::Move GreedyPolicy::Act(const Env& env, int uav) {
  if (env.step() != goals_step_) {
    std::fill(goals_.begin(), goals_.end(), kNoPos);
    goals_step_ = env.step();
  }
  const world::GridMap& grid = env.truth();  // geometry only: index <-> cell
  const uint8_t* known = env.cdm(uav);
  const Pos me = env.pos(uav);
  const int here = grid.Index(me);

  if (BackOff(env, uav, rng_)) return FallbackMove(env, uav, known, rng_);

  // Cells claimed this step by earlier UAVs it hears: their goals and their next cells.
  auto claimed = [&](Pos p) {
    for (int j = 0; j < env.num_uavs(); ++j) {
      if (j == uav || !env.Hears(uav, j)) continue;
      if (goals_[static_cast<size_t>(j)] == p || env.PendingTarget(j) == p) return true;
    }
    return false;
  };

  // The nearest unclaimed frontier cell, by BFS over what UAV `uav` knows: every cell not
  // known to be an obstacle, with a safe first step (coordination.h). Among equally near
  // ones the most enclosed (most neighbours off the grid, known obstacles or covered), so
  // that sweeps hug the boundary of what is covered instead of leaving single holes behind.
  int best = -1;
  int best_score = -1;
  auto passable = [&](int from, int to) {
    if (known[to] == kObstacle) return false;
    return from != here || SafeMove(env, uav, grid.At(to), known);
  };
  auto expand = [&](int k) {
    if (best >= 0 && bfs_.dist_at(k) > bfs_.dist_at(best)) return false;  // level done
    if (k == here || known[k] != kUncovered) return true;
    const Pos p = grid.At(k);
    if (claimed(p)) return true;
    int score = 0;
    for (Move m : world::kAllMoves) {
      const Pos q = world::Apply(p, m);
      score += !grid.InBounds(q) || known[grid.Index(q)] != kUncovered ? 1 : 0;
    }
    if (score > best_score) {
      best = k;
      best_score = score;
    }
    return true;
  };
  bfs_.Run(me, passable, expand);
  if (best >= 0) {
    goals_[static_cast<size_t>(uav)] = grid.At(best);
    return *bfs_.FirstMove(best);
  }
  return FallbackMove(env, uav, known, rng_);
}

}  // namespace sert::planners
