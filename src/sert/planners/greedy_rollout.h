// Multi-agent rollout over a greedy base policy on the fleet's map: `--planner rollout` (the
// teacher of the default learner on grids past the exact search's limits, and a planner row
// beside greedy). One-step lookahead with a base policy (Bertsekas, "Multiagent
// rollout algorithms and reinforcement learning", 2020): at every step the UAVs decide in
// index order; UAV i tries each of its moves, with the UAVs before it on the moves they have
// already chosen and those after it on the base policy's moves, then simulates the base
// policy for every UAV to the end of the episode, and keeps the move whose simulation ends
// soonest (then: fewer overlaps, then: cells covered earlier; ties keep the base policy's own
// move). In the simulation model the joint move chosen never finishes later than the base
// policy's (each UAV keeps its predecessor's simulation unless it finds a cheaper one).
//
// `--planner rollout-latency` ranks the simulations by the cells' discounted latency
// instead: the sum over the simulated steps t = 0, 1, … of 0.95^t times the cells still
// uncovered after step t, with an overlap worth a quarter of a cell-step, then the finishing
// time. On obstacle-dense layouts the model's free-space assumption makes the finishing time
// a poor guide: walls it cannot see lengthen the paths to the last cells most, while the
// order in which the near cells are covered holds up; the discount (a horizon of about 20
// steps) keeps the far future, which the model knows least, from deciding
// (docs/results/layouts).
//
// The simulation model is the UGV's map, as `optimal-online`'s (optimal_online.h): known
// obstacles blocked, every other cell free, the cells the merged CDM shows covered as
// covered, and the UAVs where they are. It never reads the ground truth, so its moves are a
// function of what connected UAVs observe. The base policy in the model: each UAV in index
// order flies one step toward the nearest uncovered cell by BFS (among equally near ones the
// most enclosed, as greedy.h), skipping cells that earlier UAVs are heading for or entering
// this step, with a first step that keeps the environment's move rules against the earlier
// UAVs (not onto one's target, no swap); a UAV with nothing reachable left stays. The moves
// UAV i tries keep the same rules against the moves chosen before it, so that the joint move
// simulated is one the environment carries out (a livelock on paper-large with 3 UAVs came
// from two UAVs simulated into the same cell).
//
// On the real environment each chosen move passes the shared move rules (coordination.h):
// an unsafe choice gives way to the best safe one in the lookahead, and a UAV blocked last
// step backs off half of the time, as greedy's do. It is centralised: one lookahead from the
// UGV's map for every UAV the UGV hears (Env::UgvHears), which are the only UAVs in the model.
// A UAV out of contact gets no command through the lost link: it flies the greedy rule
// (greedy.h) on its own map and what it hears, until the UGV hears it again.
//
// Cost: per step about 3 N simulations of the rest of the episode (a UAV's base move is not
// simulated again: its simulation is the one its predecessor chose), each N BFS per
// simulated step; bench/planner_bench.
//
// Parameters: none. Deterministic given the episode seed (its back-offs are seeded).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sert/core/rng.h"
#include "sert/planners/greedy.h"
#include "sert/world/policy.h"

namespace sert::planners {

// How a simulation ended: steps until the last reachable cell was covered, overlaps
// (entries into covered cells), the sum over steps of the cells still uncovered and, under
// kLatency, the same discounted (0.95 per step; 0 under kFinish); `rank` the objective's key
// before them (0 for kFinish, which ranks by the steps, the overlaps and the uncovered sum in
// turn). Equal costs tie (the base policy's move wins).
struct RolloutCost {
  int steps = 0;
  int overlaps = 0;
  long long uncovered_sum = 0;
  double discounted_latency = 0;
  long long rank = 0;
  friend bool operator<(const RolloutCost& a, const RolloutCost& b) {
    if (a.rank != b.rank) return a.rank < b.rank;
    if (a.steps != b.steps) return a.steps < b.steps;
    if (a.overlaps != b.overlaps) return a.overlaps < b.overlaps;
    return a.uncovered_sum < b.uncovered_sum;
  }
  friend bool operator==(const RolloutCost& a, const RolloutCost& b) = default;
};

// A teacher whose lookahead costed the moves it could make this step (learner.margin_costs):
// per UAV, per move; steps < 0 where a move was not simulated.
class MoveCosts {
 public:
  virtual ~MoveCosts() = default;
  virtual const std::array<RolloutCost, 4>& costs(int uav) const = 0;
};

class GreedyRolloutPolicy : public world::Policy, public MoveCosts {
 public:
  // What a simulation is ranked by: its finishing time (`rollout`) or the cells' latency
  // (`rollout-latency`).
  enum class Objective { kFinish, kLatency };
  explicit GreedyRolloutPolicy(Objective objective = Objective::kFinish) : objective_(objective) {}
  std::string Name() const override {
    return objective_ == Objective::kLatency ? "rollout-latency" : "rollout";
  }
  void BeginEpisode(const world::Env& env, uint64_t seed) override;
  world::Move Act(const world::Env& env, int uav) override;

  // The simulation model's state: what the UGV knows.
  struct State {
    std::vector<uint8_t> covered;  // per cell: 1 covered
    std::vector<int> pos;          // per UAV: cell index, -1 when not flying
  };
  using Cost = RolloutCost;

  // In the model, this step's: the base policy's cost and that of the joint move chosen
  // (never more steps; overlaps may be more, as the base policy may stay and a UAV may not).
  Cost base_cost() const { return base_cost_; }
  Cost joint_cost() const { return joint_cost_; }
  const std::array<Cost, 4>& costs(int uav) const override {
    return costs_[static_cast<size_t>(uav)];
  }

  // ---- the model, public for tests ----
  // Sets the model's grid (obstacles as blocked) and step limit.
  void SetModel(int rows, int cols, const std::vector<uint8_t>& blocked, int step_limit);
  // The base policy's move (a neighbour cell index, or the UAV's own cell to stay) of every
  // UAV for one step from `s`, with `forced[j]` >= 0 fixing UAV j's next cell.
  void BaseStep(const State& s, const std::vector<int>& forced, std::vector<int>& next);
  // Simulates from `s`: the first step with `forced` (-1 entries: base), then the base policy
  // for every UAV until every reachable cell is covered or the step limit.
  Cost Simulate(const State& s, const std::vector<int>& forced);
  // `c` with its rank under the objective.
  Cost Ranked(Cost c) const;

 private:
  void Decide(const world::Env& env);
  // Applies one joint step of cells `next` to `s`; adds to `c`.
  void Advance(State& s, const std::vector<int>& next, Cost& c);
  // A fresh mark for the BFS's visited cells, or for the cells claimed in one BaseStep.
  static uint32_t NextStamp(uint32_t& stamp, std::vector<uint32_t>& marks);

  int rows_ = 0, cols_ = 0, limit_ = 0;
  std::vector<uint8_t> blocked_;
  std::vector<std::array<int, 4>> nbr_;  // per cell, in move order: index or -1
  // Per cell, from blocked_: the unblocked neighbours in move order (count in free_count_),
  // and the neighbours off the grid or blocked (the fixed part of the enclosure score).
  std::vector<std::array<int, 4>> free_nbr_;
  std::vector<uint8_t> free_count_, walls_;
  // BFS scratch: a cell is visited in this BFS when seen_[k] == seen_stamp_ (no clearing
  // between searches), claimed in this BaseStep when claimed_[k] == claim_stamp_.
  std::vector<int> first_, queue_;
  std::vector<uint32_t> seen_, claimed_;
  uint32_t seen_stamp_ = 0, claim_stamp_ = 0;
  bool any_goal_ = false;  // whether the last BaseStep found a cell to head for
  int left_ = 0;           // uncovered unblocked cells in the simulation
  std::vector<int> next_, none_;
  State sim_;  // the state a simulation advances

  // Decide's scratch, kept so that a step allocates nothing.
  State model_;
  std::vector<uint8_t> model_blocked_;
  std::vector<int> forced_, base_, chosen_, trial_;

  static constexpr double kLatencyDiscount = 0.95;
  Objective objective_ = Objective::kFinish;
  double weight_ = 1;  // the discount of the simulation's next step
  Rng rng_;
  GreedyPolicy lost_;  // the UAVs out of the UGV's contact
  int decided_step_ = -1;
  Cost base_cost_, joint_cost_;
  std::vector<std::array<Cost, 4>> costs_;  // per UAV, per move (steps < 0: not a candidate)
  std::vector<int> choice_;                 // per UAV: the chosen move, -1 none
};

}  // namespace sert::planners
