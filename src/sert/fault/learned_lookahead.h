// Execution-time lookahead over a trained policy (DESIGN.md §5 "Lookahead"; not in the paper):
// `sert eval --lookahead K`, for a UGV that has the compute and the link. At every step the
// UGV runs a multi-agent rollout (Bertsekas 2020, as planners/greedy_rollout.h) whose base
// policy is the trained network itself: the UAVs it hears decide in index order; UAV i tries
// each of its moves, with the UAVs before it on the moves they chose and those after it on the
// network's moves, then simulates the network for every UAV for K steps and the greedy base
// policy of `rollout` from there to the end, and keeps the move whose simulation ends soonest
// (then fewer overlaps, then cells covered earlier); on a tie the network's own move. In the
// simulation model the joint move chosen never finishes later than the network's own
// (truncated at K steps, with the greedy completion as the terminal cost).
//
// The model is the UGV's map, as the rollout planner's: known obstacles blocked, every other
// cell free, the cells the UGV broadcast as covered covered (its merged CDM and the cells its
// shadows predicted for lost UAVs), the UAVs the UGV hears where they are, and each lost UAV
// where the UGV believes it is (its shadow's prediction under SERT-DQN+, else where it was
// last heard), flying the network in the model but not commanded; it never reads the ground
// truth. The network in the model sees each UAV's view as the
// environment builds it for a UAV in contact (world/observation.h): the model's map, the
// other simulated UAVs where they are, the targets chosen earlier in the simulated step, the
// endurance left at that step; it flies argmax Q over the learner's action mask, and the
// joint move resolves by the environment's rules (world/moves_and_collisions.h: blocked by a
// known obstacle, a shared target, a swap, or a blocked UAV's cell, to a fixed point).
//
// On the real environment the wrapped policy (the run's evaluation policy, fault_tolerant_
// policy.h) decides every UAV first, so its state (the shadows, the loop guard, the policy
// bank) follows the episode as without the lookahead; a UAV the UGV hears then takes the
// lookahead's move when the learner's action mask on its real view allows it, else the
// wrapped policy's. A UAV out of contact gets nothing through the lost link: it flies the
// wrapped policy. The networks simulated are the ones each UAV flies (the bank's after a
// failure).
//
// Cost per step: about 3 N + 1 simulations, each K steps of N network evaluations and a greedy
// completion (bench/planner_bench). Parameters: K >= 1. Deterministic: no random choices.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sert/agents/learner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/world/moves_and_collisions.h"
#include "sert/world/observation.h"
#include "sert/world/policy.h"

namespace sert::fault {

class LookaheadPolicy final : public world::Policy, public planners::MoveCosts {
 public:
  // The most learned steps simulated per lookahead (past it: the episode's end anyway).
  static constexpr int kMaxHorizon = 100'000;

  using Cost = planners::GreedyRolloutPolicy::Cost;

  // `inner` flies every UAV the lookahead does not command, and outlives this policy. Throws
  // InputError when `horizon` is outside [1, kMaxHorizon] or the learner observes only its own
  // map (MADQN: the model has one map for every UAV).
  LookaheadPolicy(FaultTolerantPolicy& inner, int horizon);
  // The same, owning `inner` (the lookahead teacher of training, train/demonstrations.h).
  LookaheadPolicy(std::unique_ptr<FaultTolerantPolicy> inner, int horizon);

  std::string Name() const override { return inner_.Name() + "+lookahead"; }
  void BeginEpisode(const world::Env& env, uint64_t seed) override;
  world::Move Act(const world::Env& env, int uav) override;
  void EndStep(const world::Env& env) override { inner_.EndStep(env); }

  // This episode's moves where the lookahead overrode the wrapped policy.
  int overrides() const { return overrides_; }
  // In the model, this step's: the network's own cost and that of the joint move chosen
  // (never more: each UAV keeps its predecessor's simulation unless it finds a cheaper one).
  Cost base_cost() const { return base_cost_; }
  Cost joint_cost() const { return joint_cost_; }
  // This step's cost of each move of UAV `uav` in the model (steps < 0: not simulated).
  const std::array<Cost, 4>& costs(int uav) const override {
    return costs_[static_cast<size_t>(uav)];
  }

  // ---- the model, public for tests ----
  // The model's state: Cell values per cell (the map) and a position per UAV (kNoPos: not in
  // the model).
  struct State {
    std::vector<uint8_t> cdm;
    std::vector<world::Pos> pos;
    std::vector<int> idle;  // each UAV's idle steps (Env::idle_steps), counted on in the model
  };
  // Sets the model from `env`'s UGV map, the UAVs the UGV hears and the networks they fly.
  void SetModel(const world::Env& env);
  const State& model() const { return model_; }
  // The network's moves of one step from `s` at `step` (the environment's step count), with
  // `forced[j]` (kNoPos: the network's) fixing UAV j's target; the targets in `targets`.
  void PolicyStep(const State& s, int step, const std::vector<world::Pos>& forced,
                  std::vector<world::Pos>& targets);
  // Applies one joint step of `targets` to `s` by the environment's rules; adds to `c`.
  void Resolve(State& s, const std::vector<world::Pos>& targets, Cost& c);
  // Simulates from the model's state: the first step with `forced`, the network to K steps,
  // then the greedy completion.
  Cost Simulate(const std::vector<world::Pos>& forced);

 private:
  void Decide(const world::Env& env);
  bool Blocked(world::Pos p) const;

  std::unique_ptr<FaultTolerantPolicy> owned_;
  FaultTolerantPolicy& inner_;
  int horizon_;
  int overrides_ = 0;
  int decided_step_ = -1;
  bool active_ = false;  // whether this step has a lookahead (some UAV heard and flying)

  // Model constants of this step.
  int rows_ = 0, cols_ = 0, step_ = 0, max_steps_ = 0;
  bool mask_known_ = false;
  agents::Learner* learner_ = nullptr;
  std::array<int, world::kMaxUavs> slot_{};
  std::array<bool, world::kMaxUavs> commanded_{};  // heard: the lookahead chooses its move
  world::ObsSpec frame_;
  State model_, sim_;
  int left_ = 0;  // uncovered unblocked cells in sim_

  // Scratch, kept so that a step allocates nothing.
  std::vector<world::Pos> none_, forced_, trial_, targets_, base_;
  world::JointMove joint_;       // the simulated step's resolution
  std::vector<uint8_t> flying_;  // per UAV: in the model
  world::LocalScratch scratch_;
  planners::GreedyRolloutPolicy completion_;
  planners::GreedyRolloutPolicy::State completion_state_;
  std::vector<uint8_t> blocked_;
  std::vector<int> no_force_;
  std::array<int, world::kMaxUavs> choice_{};  // per UAV: the lookahead's move (-1: none)
  Cost base_cost_, joint_cost_;
  std::array<std::array<Cost, 4>, world::kMaxUavs> costs_{};
};

}  // namespace sert::fault
