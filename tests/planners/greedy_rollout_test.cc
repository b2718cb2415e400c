// The multi-agent rollout over greedy, `rollout`: its simulation model (base policy, costs,
// the step limit), blind to obstacles nobody has sensed, never worse than its own base policy
// in the model, and on seeded episodes of paper-small and paper-large faster than greedy with
// every episode covered; deterministic. Its base policy's step is that of a plain BFS on
// random models.
#include "sert/planners/greedy_rollout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>

#include "sert/core/rng.h"
#include "sert/planners/greedy.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "common/test_helpers.h"
#include "test_util.h"

namespace sert::planners {
namespace {

using world::Env;
using world::World;
using State = GreedyRolloutPolicy::State;

TEST(GreedyRollout, FactoryKnowsIt) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  EXPECT_EQ(MakePlanner("rollout", *world)->Name(), "rollout");
  const auto& names = PlannerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "rollout"), names.end());
  EXPECT_FALSE(UsesExactSearch("rollout"));
}

TEST(GreedyRollout, TheBasePolicyHeadsForTheNearestUncoveredCellAndClaimsIt) {
  // A 1 x 5 corridor, UAVs at both ends of the covered middle: each heads outwards; a UAV
  // with nothing reachable left stays.
  GreedyRolloutPolicy p;
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 100);
  State s{{0, 1, 1, 1, 0}, {1, 3}};
  std::vector<int> next;
  p.BaseStep(s, {-1, -1}, next);
  EXPECT_EQ(next, (std::vector<int>{0, 4}));
  // Both next to the one uncovered cell 0: the first claims it, the second stays (its only
  // other target is claimed).
  State t{{0, 1, 1, 1, 1}, {1, 2}};
  p.BaseStep(t, {-1, -1}, next);
  EXPECT_EQ(next[0], 0);
  EXPECT_EQ(next[1], 2);
  // A forced move is taken as given and its cell claimed.
  p.BaseStep(s, {2, -1}, next);
  EXPECT_EQ(next, (std::vector<int>{2, 4}));
}

// The base policy's step as first written: one plain BFS per UAV over a distance array
// cleared before each search (the planner's own BFS marks cells with stamps and goes level
// by level, for speed; its moves must be these).
std::vector<int> PlainBaseStep(int rows, int cols, const std::vector<uint8_t>& blocked,
                               const State& s, const std::vector<int>& forced) {
  const int cells = rows * cols;
  auto neighbours = [&](int k) {
    const int r = k / cols, c = k % cols;
    return std::array<int, 4>{r > 0 ? k - cols : -1, r + 1 < rows ? k + cols : -1,
                              c > 0 ? k - 1 : -1, c + 1 < cols ? k + 1 : -1};
  };
  const size_t n = s.pos.size();
  std::vector<int> next(n, -1);
  std::vector<uint8_t> claimed(static_cast<size_t>(cells), 0);
  auto breaks_rules = [&](size_t upto, int here, int q) {
    for (size_t i = 0; i < upto; ++i) {
      if (s.pos[i] < 0 || next[i] == s.pos[i]) continue;
      if (next[i] == q || (s.pos[i] == q && next[i] == here)) return true;
    }
    return false;
  };
  for (size_t j = 0; j < n; ++j) {
    const int here = s.pos[j];
    if (here < 0) continue;
    if (forced[j] >= 0) {
      next[j] = forced[j];
      claimed[static_cast<size_t>(forced[j])] = 1;
      continue;
    }
    std::vector<int> dist(static_cast<size_t>(cells), -1), first(static_cast<size_t>(cells));
    std::vector<int> queue{here};
    dist[static_cast<size_t>(here)] = 0;
    int best = -1, best_score = -1;
    for (size_t head = 0; head < queue.size(); ++head) {
      const int k = queue[head];
      const int d = dist[static_cast<size_t>(k)];
      if (best >= 0 && d > dist[static_cast<size_t>(best)]) break;
      if (k != here && !s.covered[static_cast<size_t>(k)] && !claimed[static_cast<size_t>(k)]) {
        int score = 0;
        for (int q : neighbours(k)) {
          score += q < 0 || blocked[static_cast<size_t>(q)] || s.covered[static_cast<size_t>(q)];
        }
        if (score > best_score) {
          best = k;
          best_score = score;
        }
      }
      if (best >= 0) continue;
      for (int q : neighbours(k)) {
        if (q < 0 || blocked[static_cast<size_t>(q)] || dist[static_cast<size_t>(q)] >= 0) continue;
        if (k == here && breaks_rules(j, here, q)) continue;
        dist[static_cast<size_t>(q)] = d + 1;
        first[static_cast<size_t>(q)] = k == here ? q : first[static_cast<size_t>(k)];
        queue.push_back(q);
      }
    }
    next[j] = best < 0 ? here : first[static_cast<size_t>(best)];
    if (best >= 0) {
      claimed[static_cast<size_t>(best)] = 1;
      claimed[static_cast<size_t>(next[j])] = 1;
    }
  }
  return next;
}

TEST(GreedyRollout, TheBasePolicyStepIsThatOfAPlainBreadthFirstSearch) {
  // Random models: grids from 1 x 6 to 15 x 15 (a size kept for several instances, so that
  // the obstacles change under the same scratch), obstacles, covered cells, 1-5 UAVs (some
  // not flying) and some forced first steps.
  GreedyRolloutPolicy p;
  Rng rng(13);
  int rows = 1, cols = 6, checked = 0, moved = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    if (trial % 10 == 0) {
      rows = 1 + static_cast<int>(rng.UniformInt(15));
      cols = 6 + static_cast<int>(rng.UniformInt(10));
    }
    const int cells = rows * cols;
    const double wall = 0.3 * rng.Uniform(), cover = rng.Uniform();
    std::vector<uint8_t> blocked(static_cast<size_t>(cells));
    State s;
    s.covered.resize(static_cast<size_t>(cells));
    std::vector<int> open;
    for (int k = 0; k < cells; ++k) {
      blocked[static_cast<size_t>(k)] = rng.Uniform() < wall ? 1 : 0;
      s.covered[static_cast<size_t>(k)] = rng.Uniform() < cover ? 1 : 0;
      if (!blocked[static_cast<size_t>(k)]) open.push_back(k);
    }
    const int uavs = 1 + static_cast<int>(rng.UniformInt(5));
    if (static_cast<int>(open.size()) < uavs) continue;
    p.SetModel(rows, cols, blocked, 100);
    std::vector<int> forced(static_cast<size_t>(uavs), -1);
    for (int j = 0; j < uavs; ++j) {
      const size_t pick = j + rng.UniformInt(static_cast<uint32_t>(open.size()) - j);
      std::swap(open[static_cast<size_t>(j)], open[pick]);  // distinct cells
      const int here = open[static_cast<size_t>(j)];
      s.pos.push_back(rng.Uniform() < 0.1 ? -1 : here);
      if (s.pos.back() >= 0) s.covered[static_cast<size_t>(here)] = 1;
      const int r = here / cols, c = here % cols;
      if (s.pos.back() >= 0 && rng.Uniform() < 0.2 && c + 1 < cols &&
          !blocked[static_cast<size_t>(here + 1)]) {
        forced[static_cast<size_t>(j)] = here + 1;
      } else if (s.pos.back() >= 0 && rng.Uniform() < 0.1 && r > 0 &&
                 !blocked[static_cast<size_t>(here - cols)]) {
        forced[static_cast<size_t>(j)] = here - cols;
      }
    }
    std::vector<int> next;
    p.BaseStep(s, forced, next);
    ASSERT_EQ(next, PlainBaseStep(rows, cols, blocked, s, forced)) << "trial " << trial;
    ++checked;
    for (int j = 0; j < uavs; ++j)
      moved += s.pos[static_cast<size_t>(j)] >= 0 &&
                       next[static_cast<size_t>(j)] != s.pos[static_cast<size_t>(j)]
                   ? 1
                   : 0;
  }
  EXPECT_GT(checked, 2500);
  EXPECT_GT(moved, 2000);  // the instances exercise the search, not only UAVs that stay
}

TEST(GreedyRollout, SimulationCostsCountStepsOverlapsAndTheStepLimit) {
  GreedyRolloutPolicy p;
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 100);
  // One UAV at the left end of an uncovered corridor: 4 steps, no overlap.
  const State s{{1, 0, 0, 0, 0}, {0}};
  const auto straight = p.Simulate(s, {-1});
  EXPECT_EQ(straight.steps, 4);
  EXPECT_EQ(straight.overlaps, 0);
  EXPECT_EQ(straight.uncovered_sum, 3 + 2 + 1 + 0);
  // From the middle: going left first costs the way back over covered cells.
  const State m{{0, 0, 1, 0, 0}, {2}};
  const auto left = p.Simulate(m, {1});
  EXPECT_EQ(left.steps, 6);
  EXPECT_EQ(left.overlaps, 2);
  // A blocked cell is never entered and a walled-off cell never waited for.
  p.SetModel(1, 5, {0, 0, 1, 0, 0}, 100);
  const auto walled = p.Simulate(State{{1, 0, 0, 0, 0}, {0}}, {-1});
  EXPECT_EQ(walled.steps, 1);
  // Past the step limit with cells left: ranked after any finished simulation.
  p.SetModel(1, 5, std::vector<uint8_t>(5, 0), 2);
  const auto cut = p.Simulate(s, {-1});
  EXPECT_EQ(cut.steps, 2 + 2);
  const auto done = p.Simulate(State{{1, 1, 1, 0, 0}, {2}}, {-1});
  EXPECT_EQ(done.steps, 2);
  EXPECT_TRUE(done < cut);
  // Ranked by the finishing time, a cost is its steps, overlaps and uncovered sum alone: two
  // simulations equal in those tie (the base policy's move wins), whatever their latency.
  EXPECT_EQ(done.rank, 0);
  EXPECT_EQ(done.discounted_latency, 0.0);
  EXPECT_EQ(straight.discounted_latency, 0.0);
}

TEST(GreedyRollout, ItsChoiceIsNeverWorseInTheModelThanTheBasePolicy) {
  // At every step of seeded paper-large episodes, the joint move chosen finishes no later in
  // the model than the base policy's, and at least once sooner. (Overlaps may be more: a UAV
  // with nothing left to claim stays in the base policy, but the environment has no stay.)
  auto world = World::Make(test::PresetConfig("paper-large"));
  Env env(world);
  GreedyRolloutPolicy rollout;
  int better = 0, steps = 0;
  for (int k = 0; k < 3; ++k) {
    const uint64_t seed = EpisodeSeed(11, k);
    env.Reset(seed);
    rollout.BeginEpisode(env, PolicySeed(seed));
    while (!env.done()) {
      for (int i = 0; i < env.num_uavs(); ++i) {
        if (env.alive(i)) env.Choose(i, rollout.Act(env, i));
      }
      const auto base = rollout.base_cost();
      const auto joint = rollout.joint_cost();
      EXPECT_LE(joint.steps, base.steps)
          << "episode " << k << " step " << env.step() << ": " << joint.steps
          << " steps against the base's " << base.steps;
      better += joint.steps < base.steps ? 1 : 0;
      ++steps;
      env.Step();
    }
  }
  EXPECT_GT(better, 0) << steps << " steps";
}

TEST(GreedyRollout, AnObstacleNobodySensedDoesNotChangeItsFirstMove) {
  auto open = test::TextMapWorld("ro_far_open.txt", "U.....\n......\n");
  auto walled = test::TextMapWorld("ro_far_wall.txt", "U.....\n.....#\n");
  Env a(open);
  Env b(walled);
  a.Reset(1);
  b.Reset(1);
  GreedyRolloutPolicy pa;
  GreedyRolloutPolicy pb;
  pa.BeginEpisode(a, 1);
  pb.BeginEpisode(b, 1);
  EXPECT_EQ(pa.Act(a, 0), pb.Act(b, 0));
  EXPECT_TRUE(RunEpisode(b, pb, 1).success);
}

TEST(GreedyRollout, SeededEpisodesAreCoveredFasterThanByGreedy) {
  // Measured (README "Classical planners"): 118.5 s against greedy's 130.6 s on paper-small,
  // 488.3 s against 569.5 s on paper-large. Here: every episode covered, and fewer steps in
  // total than greedy on the same episodes.
  for (const char* preset : {"paper-small", "paper-large"}) {
    auto world = World::Make(test::PresetConfig(preset));
    Env env(world);
    GreedyRolloutPolicy rollout;
    GreedyPolicy greedy;
    int rollout_steps = 0, greedy_steps = 0;
    for (int k = 0; k < 10; ++k) {
      const uint64_t seed = EpisodeSeed(5, k);
      const EpisodeMetrics r = RunEpisode(env, rollout, seed);
      const EpisodeMetrics g = RunEpisode(env, greedy, seed);
      ASSERT_TRUE(r.success) << preset << " episode " << k;
      EXPECT_GE(r.steps, r.lb_steps);
      rollout_steps += r.steps;
      greedy_steps += g.steps;
    }
    EXPECT_LT(rollout_steps, greedy_steps) << preset;
  }
}

// UAV 1's moves in its loss window [2, 12) on episode `seed` of `world`, until it is first
// blocked or the episode ends: UAV 1 flies the rollout planner throughout; UAV 0 flies it too,
// or from the window's first step the greedy planner (`other`).
std::vector<world::Move> LostUavMoves(const std::shared_ptr<const World>& world, uint64_t seed,
                                      bool other) {
  Env env(world);
  env.Reset(seed);
  GreedyRolloutPolicy rollout;
  GreedyPolicy greedy;
  rollout.BeginEpisode(env, seed);
  greedy.BeginEpisode(env, seed);
  std::vector<world::Move> moves;
  while (!env.done() && env.step() < 12) {
    const bool lost = env.step() >= 2;
    EXPECT_EQ(env.UgvHears(1), !lost);
    world::Move m1 = world::Move::kUp;
    for (int i = 0; i < 2; ++i) {
      const world::Move m = i == 0 && other && lost ? greedy.Act(env, 0) : rollout.Act(env, i);
      env.Choose(i, m);
      if (i == 1) m1 = m;
    }
    env.Step();
    if (!lost) continue;
    moves.push_back(m1);
    if (env.last_step(1).blocked) break;
  }
  return moves;
}

TEST(GreedyRollout, ALostUavFliesOnWhatItKnowsAlone) {
  // A UAV out of the UGV's contact gets no command through the lost link: its moves depend on
  // its own map, position and the last broadcast only. UAV 0 flying otherwise in the window
  // changes the UGV's map and where UAV 0 is, which UAV 1 cannot know: UAV 1 moves the same
  // (until the two meet, when UAV 1 learns it was blocked).
  world::ScenarioConfig cfg = test::PresetConfig("paper-small");
  cfg.faults.comm_loss = {world::CommLossWindow{1, 2, 12}};
  auto world = World::Make(cfg);
  size_t compared = 0;
  for (int k = 0; k < 20; ++k) {
    const uint64_t seed = EpisodeSeed(11, k);
    const std::vector<world::Move> a = LostUavMoves(world, seed, false);
    const std::vector<world::Move> b = LostUavMoves(world, seed, true);
    const size_t n = std::min(a.size(), b.size());
    for (size_t t = 0; t < n; ++t) EXPECT_EQ(a[t], b[t]) << "episode " << k << " step " << t + 2;
    compared += n;
  }
  EXPECT_GT(compared, 100u);
}

TEST(GreedyRollout, Deterministic) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  Env env(world);
  GreedyRolloutPolicy a;
  GreedyRolloutPolicy b;
  for (int k = 0; k < 5; ++k) {
    const uint64_t seed = EpisodeSeed(3, k);
    const EpisodeMetrics ma = RunEpisode(env, a, seed);
    RunEpisode(env, b, EpisodeSeed(3, 4 - k));
    const EpisodeMetrics mb = RunEpisode(env, b, seed);
    EXPECT_EQ(ma.steps, mb.steps);
    EXPECT_EQ(ma.overlap_cells, mb.overlap_cells);
  }
}

}  // namespace
}  // namespace sert::planners
