// Boustrophedon planner (see boustrophedon.h).
#include "sert/planners/boustrophedon.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "sert/planners/coordination.h"

namespace sert::planners {

using world::Env;

std::vector<std::vector<Pos>> SnakeStrips(const world::GridMap& truth, std::span<const Pos> starts,
                                          int strips) {
  GridBfs bfs(truth.rows(), truth.cols());
  bfs.Run(starts, FreeCells(truth));
  const bool by_rows = truth.cols() >= truth.rows();
  const int lines = by_rows ? truth.rows() : truth.cols();
  const int along = by_rows ? truth.cols() : truth.rows();
  std::vector<Pos> snake;
  snake.reserve(static_cast<size_t>(bfs.num_reached()));
  for (int a = 0; a < lines; ++a) {
    for (int b = 0; b < along; ++b) {
      const int c = a % 2 == 0 ? b : along - 1 - b;
      const Pos p = by_rows ? Pos{static_cast<int16_t>(a), static_cast<int16_t>(c)}
                            : Pos{static_cast<int16_t>(c), static_cast<int16_t>(a)};
      if (bfs.reached(p)) snake.push_back(p);
    }
  }
  std::vector<std::vector<Pos>> out(static_cast<size_t>(strips));
  const auto total = static_cast<int64_t>(snake.size());
  for (int k = 0; k < strips; ++k) {
    const auto lo = static_cast<size_t>(total * k / strips);
    const auto hi = static_cast<size_t>(total * (k + 1) / strips);
    out[static_cast<size_t>(k)].assign(snake.begin() + static_cast<std::ptrdiff_t>(lo),
                                       snake.begin() + static_cast<std::ptrdiff_t>(hi));
  }
  return out;
}

void BoustrophedonPolicy::BeginEpisode(const Env& env, uint64_t seed) {
  rng_.Seed(seed);
  const world::GridMap& truth = env.truth();
  const int n = env.num_uavs();
  const auto& starts = env.starts();
  bfs_.Resize(truth.rows(), truth.cols());
  truth_cells_.assign(static_cast<size_t>(truth.size()), 0);
  for (int k = 0; k < truth.size(); ++k) {
    if (truth.BlockedAt(k))
      truth_cells_[static_cast<size_t>(k)] = static_cast<uint8_t>(world::Cell::kObstacle);
  }

  const auto strips = SnakeStrips(truth, starts, n);
  // cost[i][k][end]: BFS steps from UAV i's start to the first (end 0) or last (end 1) cell
  // of strip k.
  constexpr int kFar = std::numeric_limits<int>::max() / 16;
  const auto un = static_cast<size_t>(n);
  std::vector<int> cost(un * un * 2, 0);
  auto Slot = [un](int i, int k) {
    return (static_cast<size_t>(i) * un + static_cast<size_t>(k)) * 2;
  };
  for (int i = 0; i < n; ++i) {
    bfs_.Run(starts[static_cast<size_t>(i)], FreeCells(truth));
    for (int k = 0; k < n; ++k) {
      const auto& s = strips[static_cast<size_t>(k)];
      for (int end = 0; end < 2; ++end) {
        int c = 0;
        if (!s.empty()) {
          const int d = bfs_.dist(end == 0 ? s.front() : s.back());
          c = d == kUnreached ? kFar : d;
        }
        cost[Slot(i, k) + static_cast<size_t>(end)] = c;
      }
    }
  }
  auto best_end = [&](int i, int k) { return cost[Slot(i, k) + 1] < cost[Slot(i, k)] ? 1 : 0; };
  auto cost_of = [&](int i, int k) {
    return cost[Slot(i, k) + static_cast<size_t>(best_end(i, k))];
  };
  // Least total travel; ties to the least longest leg, then to the first permutation.
  std::vector<int> perm(static_cast<size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::vector<int> best = perm;
  int64_t best_sum = std::numeric_limits<int64_t>::max();
  int best_max = std::numeric_limits<int>::max();
  if (n > kExhaustiveAssignment) {
    // Too many for every permutation: the cheapest pair of a free UAV and a free strip, in turn.
    std::vector<uint8_t> uav_done(static_cast<size_t>(n), 0), strip_done(static_cast<size_t>(n), 0);
    for (int round = 0; round < n; ++round) {
      int bi = -1, bk = -1, bc = std::numeric_limits<int>::max();
      for (int i = 0; i < n; ++i) {
        if (uav_done[static_cast<size_t>(i)]) continue;
        for (int k = 0; k < n; ++k) {
          if (strip_done[static_cast<size_t>(k)] || cost_of(i, k) >= bc) continue;
          bi = i;
          bk = k;
          bc = cost_of(i, k);
        }
      }
      best[static_cast<size_t>(bi)] = bk;
      uav_done[static_cast<size_t>(bi)] = 1;
      strip_done[static_cast<size_t>(bk)] = 1;
    }
  } else {
    do {
      int64_t sum = 0;
      int worst = 0;
      for (int i = 0; i < n; ++i) {
        const int c = cost_of(i, perm[static_cast<size_t>(i)]);
        sum += c;
        worst = std::max(worst, c);
      }
      if (sum < best_sum || (sum == best_sum && worst < best_max)) {
        best_sum = sum;
        best_max = worst;
        best = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }

  routes_.assign(static_cast<size_t>(n), {});
  followers_.assign(static_cast<size_t>(n), Follower{});
  for (int i = 0; i < n; ++i) {
    const int k = best[static_cast<size_t>(i)];
    auto& route = routes_[static_cast<size_t>(i)];
    route = strips[static_cast<size_t>(k)];
    if (best_end(i, k) == 1) std::reverse(route.begin(), route.end());
  }
}

world::Move BoustrophedonPolicy::Act(const Env& env, int uav) {
  const world::GridMap& truth = env.truth();
  const auto& route = routes_[static_cast<size_t>(uav)];
  Follower& f = followers_[static_cast<size_t>(uav)];
  // Cells already covered (by this UAV on its way, or by another) need no visit.
  while (f.next < route.size() && env.Covered(route[f.next])) ++f.next;
  if (f.next >= route.size()) return FallbackMove(env, uav, truth_cells_.data(), rng_);

  const Pos me = env.pos(uav);
  if (f.field_for != static_cast<int>(f.next)) {
    bfs_.Run(route[f.next], FreeCells(truth));
    f.dist = bfs_.distances();
    f.field_for = static_cast<int>(f.next);
    f.best = f.dist[static_cast<size_t>(truth.Index(me))];
    f.stalled = 0;
  }
  const int here = f.dist[static_cast<size_t>(truth.Index(me))];
  if (here < f.best) {
    f.best = here;
    f.stalled = 0;
  } else if (++f.stalled >= kStallSteps) {
    f.stalled = 0;
    f.wander = 1 + static_cast<int>(rng_.UniformInt(kMaxWander));
  }
  if (f.wander > 0) {
    --f.wander;
    return FallbackMove(env, uav, truth_cells_.data(), rng_);
  }
  if (BackOff(env, uav, rng_)) return FallbackMove(env, uav, truth_cells_.data(), rng_);
  // Moves toward the cell, best first (ties in Move order): the first safe one on a
  // shortest path, else give way.
  struct Option {
    int dist;
    Move move;
  };
  Option options[world::kNumMoves];
  int count = 0;
  for (Move m : world::kAllMoves) {
    const Pos q = world::Apply(me, m);
    if (!truth.InBounds(q) || truth.Blocked(q)) continue;
    const int d = f.dist[static_cast<size_t>(truth.Index(q))];
    if (d != kUnreached) options[count++] = {d, m};
  }
  std::stable_sort(options, options + count,
                   [](const Option& a, const Option& b) { return a.dist < b.dist; });
  for (int k = 0; k < count && options[k].dist == options[0].dist; ++k) {
    if (SafeMove(env, uav, world::Apply(me, options[k].move), truth_cells_.data())) {
      return options[k].move;
    }
  }
  return YieldMove(env, uav, truth_cells_.data(), rng_);
}

}  // namespace sert::planners
