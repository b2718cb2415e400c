// Multi-agent rollout over a greedy base policy (see greedy_rollout.h).
#include "sert/planners/greedy_rollout.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "sert/planners/coordination.h"

namespace sert::planners {

using world::Cell;
using world::Env;

namespace {
constexpr auto kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr auto kObstacle = static_cast<uint8_t>(Cell::kObstacle);
constexpr int kNone = -1;

// Whether a UAV moving from cell `here` into `q` breaks the environment's move rules
// (coordination.h) against UAVs i < upto that moved from pos[i] to next[i] this step (kNone:
// not flying, or no move): the same target, or a swap. A UAV that stays (the model only)
// blocks nothing.
bool BreaksMoveRules(const std::vector<int>& pos, const std::vector<int>& next, size_t upto,
                     int here, int q) {
  for (size_t i = 0; i < upto; ++i) {
    if (pos[i] < 0 || next[i] == pos[i]) continue;
    if (next[i] == q || (pos[i] == q && next[i] == here)) return true;
  }
  return false;
}
}  // namespace

uint32_t GreedyRolloutPolicy::NextStamp(uint32_t& stamp, std::vector<uint32_t>& marks) {
  if (++stamp == 0) {  // wrapped: clear the old marks once
    std::fill(marks.begin(), marks.end(), 0u);
    stamp = 1;
  }
  return stamp;
}

void GreedyRolloutPolicy::SetModel(int rows, int cols, const std::vector<uint8_t>& blocked,
                                   int step_limit) {
  const int cells = rows * cols;
  if (rows != rows_ || cols != cols_) {
    rows_ = rows;
    cols_ = cols;
    nbr_.assign(static_cast<size_t>(cells), {kNone, kNone, kNone, kNone});
    for (int k = 0; k < cells; ++k) {
      const int r = k / cols, c = k % cols;
      auto& n = nbr_[static_cast<size_t>(k)];  // up, down, left, right (world::Move order)
      if (r > 0) n[0] = k - cols;
      if (r + 1 < rows) n[1] = k + cols;
      if (c > 0) n[2] = k - 1;
      if (c + 1 < cols) n[3] = k + 1;
    }
    first_.assign(static_cast<size_t>(cells), 0);
    queue_.assign(static_cast<size_t>(cells), 0);
    seen_.assign(static_cast<size_t>(cells), 0u);
    claimed_.assign(static_cast<size_t>(cells), 0u);
    seen_stamp_ = claim_stamp_ = 0;
    free_nbr_.resize(static_cast<size_t>(cells));
    free_count_.resize(static_cast<size_t>(cells));
    walls_.resize(static_cast<size_t>(cells));
  }
  blocked_.assign(blocked.begin(), blocked.end());
  for (int k = 0; k < cells; ++k) {
    auto& free = free_nbr_[static_cast<size_t>(k)];
    uint8_t count = 0, walls = 0;
    for (int q : nbr_[static_cast<size_t>(k)]) {
      if (q < 0 || blocked_[static_cast<size_t>(q)]) {
        ++walls;
      } else {
        free[count++] = q;
      }
    }
    free_count_[static_cast<size_t>(k)] = count;
    walls_[static_cast<size_t>(k)] = walls;
  }
  limit_ = step_limit;
}

void GreedyRolloutPolicy::BaseStep(const State& s, const std::vector<int>& forced,
                                   std::vector<int>& next) {
  const size_t n = s.pos.size();
  next.assign(n, kNone);
  const uint32_t claim = NextStamp(claim_stamp_, claimed_);
  any_goal_ = false;
  const uint8_t* covered = s.covered.data();
  for (size_t j = 0; j < n; ++j) {
    const int here = s.pos[j];
    if (here < 0) continue;
    if (forced[j] >= 0) {
      next[j] = forced[j];
      claimed_[static_cast<size_t>(forced[j])] = claim;
      continue;
    }
    // BFS over the unblocked cells for the nearest unclaimed uncovered cell, the most
    // enclosed among equally near ones (walls, obstacles and covered cells around it), then
    // the first reached. Level by level: the queue holds one level after another, and a
    // cell's first step is that of the cell it was reached from.
    const uint32_t seen = NextStamp(seen_stamp_, seen_);
    int* queue = queue_.data();
    int* first = first_.data();
    uint32_t* marks = seen_.data();
    const uint32_t* claimed = claimed_.data();
    marks[here] = seen;
    int tail = 0;
    {  // level 1: the first steps that keep the move rules against the earlier UAVs
      const auto& free = free_nbr_[static_cast<size_t>(here)];
      for (int f = 0; f < free_count_[static_cast<size_t>(here)]; ++f) {
        const int q = free[static_cast<size_t>(f)];
        if (BreaksMoveRules(s.pos, next, j, here, q)) continue;
        marks[q] = seen;
        first[q] = q;
        queue[tail++] = q;
      }
    }
    int best = kNone, best_score = -1;
    for (int head = 0, level_end = tail; head < tail;) {
      if (head == level_end) {
        if (best >= 0) break;  // the nearest level is done
        level_end = tail;
      }
      const int k = queue[head++];
      const auto& free = free_nbr_[static_cast<size_t>(k)];
      const int count = free_count_[static_cast<size_t>(k)];
      if (!covered[k] && claimed[k] != claim) {
        int score = walls_[static_cast<size_t>(k)];
        for (int f = 0; f < count; ++f) score += covered[free[static_cast<size_t>(f)]] != 0 ? 1 : 0;
        if (score > best_score) {
          best = k;
          best_score = score;
        }
      }
      if (best >= 0) continue;  // no need to look further than this level
      const int from = first[k];
      for (int f = 0; f < count; ++f) {
        const int q = free[static_cast<size_t>(f)];
        if (marks[q] == seen) continue;
        marks[q] = seen;
        first[q] = from;
        queue[tail++] = q;
      }
    }
    if (best < 0) {
      next[j] = here;  // nothing reachable left (or no rule-abiding first step): stay
      continue;
    }
    any_goal_ = true;
    next[j] = first_[static_cast<size_t>(best)];
    claimed_[static_cast<size_t>(best)] = claim;
    claimed_[static_cast<size_t>(next[j])] = claim;
  }
}

void GreedyRolloutPolicy::Advance(State& s, const std::vector<int>& next, Cost& c) {
  for (size_t j = 0; j < s.pos.size(); ++j) {
    if (s.pos[j] < 0) continue;
    const bool moved = next[j] != s.pos[j];
    s.pos[j] = next[j];
    uint8_t& cov = s.covered[static_cast<size_t>(next[j])];
    if (cov) {
      c.overlaps += moved ? 1 : 0;
    } else {
      cov = 1;
      --left_;
    }
  }
  ++c.steps;
  c.uncovered_sum += left_;
  if (objective_ == Objective::kLatency) {
    c.discounted_latency += weight_ * left_;
    weight_ *= kLatencyDiscount;
  }
}

GreedyRolloutPolicy::Cost GreedyRolloutPolicy::Simulate(const State& from,
                                                        const std::vector<int>& forced) {
  State& s = sim_;
  s.covered.assign(from.covered.begin(), from.covered.end());
  s.pos.assign(from.pos.begin(), from.pos.end());
  left_ = 0;
  for (size_t k = 0; k < s.covered.size(); ++k) left_ += !s.covered[k] && !blocked_[k] ? 1 : 0;
  Cost c;
  weight_ = 1;
  std::vector<int>& next = next_;
  const std::vector<int>& none = none_;
  none_.assign(s.pos.size(), kNone);
  BaseStep(s, forced, next);
  Advance(s, next, c);
  while (c.steps < limit_) {
    BaseStep(s, none, next);
    if (!any_goal_) return Ranked(c);
    Advance(s, next, c);
  }
  // Out of steps with cells left: ranked after every simulation that finished.
  BaseStep(s, none, next);
  if (any_goal_) c.steps = limit_ + left_;
  return Ranked(c);
}

GreedyRolloutPolicy::Cost GreedyRolloutPolicy::Ranked(Cost c) const {
  // Under kFinish the latency stays 0 (Advance), so it is no part of the cost nor of its ties.
  if (objective_ == Objective::kLatency) {
    c.rank = std::llround(4000 * c.discounted_latency) + 1000LL * c.overlaps;
  }
  return c;
}

void GreedyRolloutPolicy::BeginEpisode(const Env& env, uint64_t seed) {
  rng_.Seed(seed);
  lost_.BeginEpisode(env, DeriveSeed(seed, 1));
  rows_ = cols_ = 0;  // SetModel sizes the scratch on the first step
  decided_step_ = -1;
  costs_.assign(static_cast<size_t>(env.num_uavs()), {});
  choice_.assign(static_cast<size_t>(env.num_uavs()), kNone);
}

void GreedyRolloutPolicy::Decide(const Env& env) {
  const int cells = env.rows() * env.cols();
  const uint8_t* cdm = env.ugv_cdm();
  std::vector<uint8_t>& blocked = model_blocked_;
  State& s = model_;
  blocked.assign(static_cast<size_t>(cells), 0);
  s.covered.assign(static_cast<size_t>(cells), 0);
  for (int k = 0; k < cells; ++k) {
    blocked[static_cast<size_t>(k)] = cdm[k] == kObstacle ? 1 : 0;
    s.covered[static_cast<size_t>(k)] = cdm[k] == kCovered ? 1 : 0;
  }
  const int n = env.num_uavs();
  s.pos.assign(static_cast<size_t>(n), kNone);
  for (int j = 0; j < n; ++j) {
    // The UGV plans for the UAVs it hears, from where they report to be; a lost UAV flies on
    // its own (Act) and is not in the model.
    if (!env.alive(j) || env.retired(j) || !env.UgvHears(j)) continue;
    const int k = env.truth().Index(env.pos(j));  // geometry only: cell -> index
    s.pos[static_cast<size_t>(j)] = k;
    s.covered[static_cast<size_t>(k)] = 1;  // a UAV's own cell is covered
  }
  SetModel(env.rows(), env.cols(), blocked, env.world().max_steps() - env.step());
  // forced[j]: the cell UAV j has chosen, kNone where that is the base policy's own move, so
  // that the simulation of a UAV's base move is exactly that of its predecessor's choice (the
  // base policy claims its goal too, a forced move only its cell). That simulation's cost is
  // joint_cost_, so a UAV's base move is not simulated again.
  std::vector<int>& forced = forced_;
  forced.assign(static_cast<size_t>(n), kNone);
  base_cost_ = joint_cost_ = Simulate(s, forced);
  std::vector<int>& base = base_;
  std::vector<int>& chosen = chosen_;  // the cells chosen so far
  chosen.assign(static_cast<size_t>(n), kNone);
  for (int i = 0; i < n; ++i) {
    auto& costs = costs_[static_cast<size_t>(i)];
    for (Cost& c : costs) c.steps = -1;
    choice_[static_cast<size_t>(i)] = kNone;
    const int here = s.pos[static_cast<size_t>(i)];
    if (here < 0) continue;
    BaseStep(s, forced, base);
    const int base_cell = base[static_cast<size_t>(i)];
    const uint8_t legal = env.LegalMask(i);
    int best = kNone;
    for (int m = 0; m < world::kNumMoves; ++m) {
      const int q = nbr_[static_cast<size_t>(here)][static_cast<size_t>(m)];
      if (q < 0 || blocked_[static_cast<size_t>(q)] || !(legal & (1u << m))) continue;
      if (BreaksMoveRules(s.pos, chosen, static_cast<size_t>(i), here, q)) continue;
      if (q == base_cell) {
        costs[static_cast<size_t>(m)] = joint_cost_;  // = Simulate(s, forced)
      } else {
        trial_.assign(forced.begin(), forced.end());
        trial_[static_cast<size_t>(i)] = q;
        costs[static_cast<size_t>(m)] = Simulate(s, trial_);
      }
      if (best < 0) {
        best = m;
        continue;
      }
      const Cost& c = costs[static_cast<size_t>(m)];
      const Cost& b = costs[static_cast<size_t>(best)];
      const int best_cell = nbr_[static_cast<size_t>(here)][static_cast<size_t>(best)];
      // Strictly cheaper wins; on a tie the base policy's move.
      if (c < b || (c == b && q == base_cell && best_cell != base_cell)) best = m;
    }
    if (best < 0) continue;
    choice_[static_cast<size_t>(i)] = best;
    const int cell = nbr_[static_cast<size_t>(here)][static_cast<size_t>(best)];
    forced[static_cast<size_t>(i)] = cell == base_cell ? kNone : cell;
    chosen[static_cast<size_t>(i)] = cell;
    joint_cost_ = costs[static_cast<size_t>(best)];
  }
  decided_step_ = env.step();
}

world::Move GreedyRolloutPolicy::Act(const Env& env, int uav) {
  // Out of the UGV's contact a UAV gets no command: it flies the greedy rule on its own map.
  if (!env.UgvHears(uav)) return lost_.Act(env, uav);
  if (env.step() != decided_step_) Decide(env);
  const uint8_t* known = env.cdm(uav);
  if (BackOff(env, uav, rng_)) return FallbackMove(env, uav, known, rng_);
  const int chosen = choice_[static_cast<size_t>(uav)];
  if (chosen < 0) return FallbackMove(env, uav, known, rng_);
  const auto& costs = costs_[static_cast<size_t>(uav)];
  // The chosen move if it is safe, else the cheapest safe one in the lookahead.
  std::array<int, world::kNumMoves> order{};
  std::iota(order.begin(), order.end(), 0);
  auto before = [&](int a, int b) {
    if (a == chosen || b == chosen) return a == chosen && b != chosen;
    const bool va = costs[static_cast<size_t>(a)].steps >= 0;
    const bool vb = costs[static_cast<size_t>(b)].steps >= 0;
    if (va != vb) return va;
    return va && costs[static_cast<size_t>(a)] < costs[static_cast<size_t>(b)];
  };
  // A stable insertion sort of the four moves (std::stable_sort takes a heap buffer).
  for (size_t k = 1; k < order.size(); ++k) {
    for (size_t j = k; j > 0 && before(order[j], order[j - 1]); --j)
      std::swap(order[j], order[j - 1]);
  }
  for (int m : order) {
    if (costs[static_cast<size_t>(m)].steps < 0) break;
    const auto move = static_cast<world::Move>(m);
    if (SafeMove(env, uav, world::Apply(env.pos(uav), move), known)) return move;
  }
  return FallbackMove(env, uav, known, rng_);
}

}  // namespace sert::planners
