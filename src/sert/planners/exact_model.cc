// The joint-move model of the exact search (see exact_model.h).
#include "sert/planners/exact_model.h"

#include <algorithm>
#include <bit>

#include "sert/core/error.h"
#include "sert/planners/exact_search.h"
#include "sert/planners/grid_search.h"

namespace sert::planners {

namespace {
// Whether a move's target (a cell, or kHover) is `cell`.
bool Is(int8_t target, uint8_t cell) { return target >= 0 && static_cast<uint8_t>(target) == cell; }
}  // namespace

ExactModel::ExactModel(const world::GridMap& truth, std::span<const world::Pos> positions,
                       bool mask_obstacle_moves)
    : cols_(truth.cols()) {
  GridBfs bfs(truth.rows(), truth.cols());
  bfs.Run(positions, FreeCells(truth));
  if (bfs.num_reached() > kMaxExactCells) {
    ThrowInput("the exact search holds at most {} reachable free cells; this map has {}",
               kMaxExactCells, bfs.num_reached());
  }
  cell_of_.assign(static_cast<size_t>(truth.size()), -1);
  for (int k = 0; k < truth.size(); ++k) {
    if (bfs.dist_at(k) == kUnreached) continue;
    cell_of_[static_cast<size_t>(k)] = static_cast<int>(pos_of_.size());
    pos_of_.push_back(truth.At(k));
  }
  const auto f = pos_of_.size();
  all_ = f == 64 ? ~uint64_t{0} : (uint64_t{1} << f) - 1;

  options_.resize(f);
  num_options_.assign(f, 0);
  neighbours_.assign(f, 0);
  for (size_t a = 0; a < f; ++a) {
    const world::Pos p = pos_of_[a];
    colour_[static_cast<size_t>((p.row + p.col) & 1)] |= uint64_t{1} << a;
    int obstacle_move = -1;
    uint8_t n = 0;
    for (const world::Move m : world::kAllMoves) {
      const world::Pos q = world::Apply(p, m);
      if (!truth.InBounds(q)) continue;
      if (truth.Blocked(q)) {
        if (obstacle_move < 0) obstacle_move = static_cast<int>(m);
        continue;
      }
      options_[a][n++] = {m, static_cast<int8_t>(CellOf(q))};
      neighbours_[a] |= uint64_t{1} << CellOf(q);
    }
    // One obstacle move stands for all; masked ones are legal only when nothing else is.
    if (obstacle_move >= 0 && (!mask_obstacle_moves || n == 0)) {
      options_[a][n++] = {static_cast<world::Move>(obstacle_move), kHover};
    }
    num_options_[a] = n;
  }

  // All-pairs distances over the model's cells, and the balls of every radius.
  dist_.assign(f * f, kUnreachable);
  ball_.assign(f * (f + 1), 0);
  std::vector<int> queue(f);
  for (size_t a = 0; a < f; ++a) {
    int* d = &dist_[a * f];
    size_t head = 0;
    size_t tail = 0;
    d[a] = 0;
    queue[tail++] = static_cast<int>(a);
    while (head < tail) {
      const int c = queue[head++];
      for (const Option& o : Options(c)) {
        if (o.target == kHover || d[o.target] != kUnreachable) continue;
        d[o.target] = d[c] + 1;
        queue[tail++] = static_cast<uint8_t>(o.target);
      }
    }
    for (size_t r = 0; r <= f; ++r) {
      uint64_t ball = 0;
      for (size_t b = 0; b < f; ++b) {
        if (d[b] <= static_cast<int>(r)) ball |= uint64_t{1} << b;
      }
      ball_[a * (f + 1) + r] = ball;
    }
  }
}

void ExactModel::Resolve(int n, const uint8_t* pos, const int8_t* target, uint8_t* out,
                         bool* blocked, bool uav_collisions) {
  // As Env::ResolveMoves: into an obstacle, onto the same cell, or a swap: blocked; then a
  // move onto the cell of a blocked UAV is blocked too, to a fixed point.
  for (int i = 0; i < n; ++i) blocked[i] = target[i] == kHover;
  for (int i = 0; i < n && uav_collisions; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const bool same = target[i] != kHover && target[i] == target[j];
      const bool swap = Is(target[i], pos[j]) && Is(target[j], pos[i]);
      if (same || swap) blocked[i] = blocked[j] = true;
    }
  }
  for (bool changed = uav_collisions; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (blocked[i]) continue;
      for (int j = 0; j < n; ++j) {
        if (j != i && blocked[j] && Is(target[i], pos[j])) {
          blocked[i] = true;
          changed = true;
          break;
        }
      }
    }
  }
  for (int i = 0; i < n; ++i) out[i] = blocked[i] ? pos[i] : static_cast<uint8_t>(target[i]);
}

bool ExactModel::Feasible(const uint8_t* pos, int n, uint64_t uncovered, int wasted, int r) const {
  if (std::popcount(uncovered) + wasted > n * r) return false;
  const auto f = pos_of_.size();
  const auto radius = static_cast<size_t>(std::min(r, static_cast<int>(f)));
  const int far = (r + 1) / 2;  // new cells of the other colour than the UAV's cell
  const int near = r / 2;       // of its own colour
  // Over subsets T of UAVs: the union of their balls and their capacity per colour.
  SERT_CHECK(n <= kMaxExactUavs);
  std::array<uint64_t, 1 << kMaxExactUavs> reach;
  std::array<std::array<int, 2>, 1 << kMaxExactUavs> cap;
  reach[0] = 0;
  cap[0] = {0, 0};
  const int subsets = 1 << n;
  for (int t = 1; t < subsets; ++t) {
    const int i = std::countr_zero(static_cast<unsigned>(t));
    const int rest = t & (t - 1);
    const size_t a = pos[i];
    const int colour = (pos_of_[a].row + pos_of_[a].col) & 1;
    reach[static_cast<size_t>(t)] = reach[static_cast<size_t>(rest)] | ball_[a * (f + 1) + radius];
    cap[static_cast<size_t>(t)] = cap[static_cast<size_t>(rest)];
    cap[static_cast<size_t>(t)][static_cast<size_t>(colour)] += near;
    cap[static_cast<size_t>(t)][static_cast<size_t>(1 - colour)] += far;
  }
  // The cells that only the UAVs of S can reach are left to S's capacity.
  for (int s = 0; s < subsets; ++s) {
    const uint64_t only_s = uncovered & ~reach[static_cast<size_t>((subsets - 1) ^ s)];
    for (size_t c = 0; c < 2; ++c) {
      if (std::popcount(only_s & colour_[c]) > cap[static_cast<size_t>(s)][c]) return false;
    }
  }
  return true;
}

int ExactModel::RemainingSteps(const uint8_t* pos, int n, uint64_t uncovered, int limit) const {
  if (uncovered == 0) return 0;
  // Traps: after entering one the UAV wastes its next step, unless it is its last.
  int traps = 0;
  for (uint64_t u = uncovered; u != 0; u &= u - 1) {
    const auto v = static_cast<size_t>(std::countr_zero(u));
    if ((neighbours_[v] & uncovered) == 0 || std::popcount(neighbours_[v]) == 1) ++traps;
  }
  const int wasted = std::max(0, traps - n);
  // At most n new cells a step.
  for (int r = std::max(1, (std::popcount(uncovered) + wasted + n - 1) / n); r <= limit; ++r) {
    if (Feasible(pos, n, uncovered, wasted, r)) return r;
  }
  const auto f = pos_of_.size();
  uint64_t reach = 0;
  for (int i = 0; i < n; ++i) reach |= ball_[static_cast<size_t>(pos[i]) * (f + 1) + f];
  return (uncovered & ~reach) != 0 ? kUnreachable : limit + 1;
}

}  // namespace sert::planners
