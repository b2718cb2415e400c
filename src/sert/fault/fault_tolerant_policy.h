// Fault-tolerant execution of a trained learner (DESIGN.md §5; paper §4.5, §5.7):
//
// kPlus (SERT-DQN+, a SERT-DQN learner):
//   - a UAV the UGV hears acts on argmax_a Q_i(s_i, a); at the start of each step the UGV
//     computes, for every UAV it hears, q_int_i(a) = w_i(S) Q_i(s_i, a) + Σ_{j≠i} w_j(S)
//     max_a' Q_j(s_j, a') (lost_uav.h) and sends it; the UAV keeps the last one;
//   - a lost UAV acts on argmax_a (N · Q_i(s_i, a) + q_int_last_i(a)) / 2 (paper §4.5.1),
//     N the number of UAVs still in the mission (failed and returned ones left out);
//   - the UGV shadows each lost UAV (paper §4.5.2): it runs that UAV's primary network, with
//     the same rule, on the UGV's own view (its broadcast CDM with earlier predictions, the
//     believed positions, the heard UAVs' targets, `connected = 0`), and writes the predicted
//     cell into the env's prediction layer (Env::Predict), which the exchange broadcasts; the
//     env reverts the layer when the UAV is heard again. A UAV flying home under the return
//     rule (fault_runner.h) is not shadowed: when it turns home the UGV drops its prediction
//     layer (Env::ClearPrediction; the UGV knows the rule and cannot know the UAV's way home,
//     which follows the UAV's own CDM), so the cells predicted for it read uncovered again
//     and its position is the last one heard until it docks and hands its CDM over.
//   The UGV's S has the believed positions and the broadcast CDM.
// kStale (SERT-DQN without +, MADQN, QMIX, VDN under the same faults): every UAV acts
//   greedily on its own view, stale while lost; the UGV predicts nothing.
// Both: after failures or returns the survivors switch to the bank's networks for the new
// fleet size where the bank has them, else keep the last networks they flew (policy_bank.h);
// networks_flown() says, per UAV, the fleet size and slot of the networks it flew last.
// Prediction counts for the fault metrics: the cells predicted for a UAV during one loss
// window, and those of them the UAV did not visit in it (judged on the ground truth).
// With `loop_guard` every UAV, and the UGV's shadow of a lost one, passes its move through a
// LoopGuard (loop_guard.h); loop_guard_overrides() counts the moves it changed.
// Each step allocates nothing.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sert/agents/learner.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/loop_guard.h"
#include "sert/fault/lost_uav.h"
#include "sert/fault/lost_uav_replica.h"
#include "sert/fault/policy_bank.h"
#include "sert/world/observation.h"
#include "sert/world/policy.h"

namespace sert::fault {

enum class ExecutionMode { kPlus, kStale };

class FaultTolerantPolicy final : public world::Policy, public UgvHook {
 public:
  // Throws InputError for kPlus with a learner other than SERT-DQN.
  FaultTolerantPolicy(std::shared_ptr<agents::Learner> learner, PolicyBank bank, ExecutionMode mode,
                      std::string name, bool loop_guard = false);

  std::string Name() const override { return name_; }
  void BeginEpisode(const world::Env& env, uint64_t seed) override;
  world::Move Act(const world::Env& env, int uav) override;
  void EndStep(const world::Env& env) override;

  void BeforeStep(world::Env& env, const uint8_t* returning) override;
  PredictionStats prediction_stats() const override { return stats_; }

  // The last q_int UAV `uav` received (zeros before the first).
  const QRow& q_int_last(int uav) const { return q_int_last_[static_cast<size_t>(uav)]; }
  const NetworkAssignment& assignment() const { return assign_; }
  // UAV `uav`'s idle steps (Env::idle_steps) as the UGV knows them: the replica's count, from
  // what it last heard (SERT-DQN+), else 0.
  int KnownIdleSteps(int uav) const { return replica_.idle_steps(uav); }
  // Per UAV of the fleet, the networks it flew last in this episode: the fleet size of their
  // learner and its slot there (a UAV that left the mission keeps the last ones it flew).
  struct Networks {
    int fleet = 0;
    int slot = -1;
  };
  Networks networks_flown(int uav) const { return flown_[static_cast<size_t>(uav)]; }
  // The UAVs' moves this episode that the loop guard changed (0 without the guard).
  int loop_guard_overrides() const { return guard_.overrides(); }
  // The number of UAVs in the mission, the N of the lost-UAV rule.
  int survivors() const { return survivors_; }
  // The UGV's view of UAV `uav` for its shadow (see above).
  world::LocalView ShadowView(const world::Env& env, int uav, world::LocalScratch& scratch) const;
  // What the learner observes (the merged map, or MADQN's own).
  world::ObsKind obs_kind() const { return kind_; }
  // The moves UAV `uav`'s networks choose among on its view in this decision phase.
  uint8_t ActionMaskOf(const world::Env& env, int uav) const;
  // Another executor (learned_lookahead.h) flies `move` for UAV `uav` in place of this
  // policy's Act: the UGV hears that target instead.
  void UseMove(const world::Env& env, int uav, world::Move move);

 private:
  void StartStep(const world::Env& env);  // fleet change, then the UGV's q_int broadcast
  void Broadcast(const world::Env& env);
  QRow Values(int uav, const world::LocalView& view);
  uint8_t ShadowLegal(const world::Env& env, world::Pos p) const;
  void CloseWindow(int uav);
  void SetAssignment(const NetworkAssignment& a);

  std::shared_ptr<agents::Learner> learner_;
  PolicyBank bank_;
  ExecutionMode mode_;
  std::string name_;
  world::ObsKind kind_;
  bool loop_guard_;
  LoopGuard guard_;                                   // the UAVs' own
  LoopGuard shadow_guard_;                            // the UGV's copy for the shadows of lost UAVs
  LostUavReplica replica_;                            // the UGV's replica of each lost UAV's view
  std::array<uint8_t, world::kMaxUavs> returning_{};  // flying home (the last BeforeStep's)
  std::array<uint8_t, world::kMaxUavs> first_lost_{};  // this step opens a loss window

  NetworkAssignment assign_;
  std::array<uint8_t, world::kMaxUavs> active_{};
  int survivors_ = 0;
  std::array<Networks, world::kMaxUavs> flown_{};
  int started_step_ = -1;
  std::array<QRow, world::kMaxUavs> q_int_last_{};

  // Broadcast scratch, per slot of the assigned learner.
  std::array<world::LocalView, world::kMaxUavs> views_{};
  std::array<world::LocalScratch, world::kMaxUavs> scratch_{};
  std::array<int, world::kMaxUavs> nets_{};
  std::array<QRow, world::kMaxUavs> q_{};
  std::array<float, world::kMaxUavs> w_{};
  std::array<uint8_t, world::kMaxUavs> legal_{};
  std::array<uint8_t, world::kMaxUavs> slot_active_{};
  std::array<world::Pos, world::kMaxUavs> positions_{};

  // Loss windows for the prediction counts: [uav * cells + c].
  int cells_ = 0;
  std::array<uint8_t, world::kMaxUavs> in_window_{};
  std::vector<uint8_t> predicted_;
  std::vector<uint8_t> visited_;
  PredictionStats stats_;
};

}  // namespace sert::fault
