// Compact replay storage (DESIGN.md §4, "Storage"; paper §4.3-4.4). The buffer keeps, for
// every step of every episode, one snapshot per UAV slot of what that UAV knew when it
// decided — its CDM bytes, the positions it knew of, the targets it saw, its action, reward
// and flags — and never a float observation: observations are encoded when a batch is drawn.
// The next state of a transition is the same UAV's snapshot one step later (a step "group"
// later); after an episode's last step a final next-only group is written. The joint
// transition of step k (the intermediate / QMIX / VDN buffer D_shared) is the whole group k.
//
// The global state of a group is rebuilt from its snapshots: every UAV's true position (its
// own entry) and the element-wise max of the group's CDMs — exactly the UGV's merged CDM
// whenever every UAV is connected, as in training.
//
// Demonstrations (DQfD): episodes written before Pin() stay in a pinned prefix of the store
// for good, flagged kDemo, and the ring of agent experience runs over the rest; the uniform
// draws (SampleGroup, SampleShared, SampleOwn) read the ring only, SampleDemo the prefix.
//
// Move steps (learner.margin_costs): a store made with `move_steps` also keeps, per
// UAV-transition, the steps more than its label's that the rollout planner's lookahead foresaw
// after each move (LabelSteps, ExtraSteps), in 2 more bytes.
//
// Grids of several sizes (train.grid_sides): a store made `sized` holds snapshots of any grid up
// to its own, each with its size, in 2 more bytes; views, masks and encodings read each
// snapshot on its own grid.
//
// The idle input (world::ObsSpec::idle_input): a store of a frame with it keeps each
// snapshot's idle steps in 1 more byte.
//
// Memory: cells + 4 * uavs + 8 bytes per UAV-transition (10 with move steps, 2 more sized, 1
// more with the idle input), plus one final group per episode.
// Grids are limited to 255 x 255 cells here (positions are stored as bytes).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"

namespace sert::replay {

using world::Env;
using world::ObsKind;
using world::Pos;

// Flags of one snapshot.
enum SnapshotFlags : uint8_t {
  kAlive = 1,      // the UAV was alive at this step (failed UAVs are never sampled)
  kConnected = 2,  // connected flag of the observation
  kTerminal = 4,   // the transition ended the episode without bootstrap (success, all failed)
  kLast = 8,       // the transition is the episode's last (terminal or truncated)
  kFinal = 16,     // a next-only group after an episode's last step: never a transition
  kFailed = 32,    // the UAV failed during this step: its own transition has no bootstrap
  kDemo = 64,      // a demonstration (the pinned prefix)
  kExpert = 128,   // labelled by the demonstrating planner: it flew the planner's move
                   // (learner.expert_mix), or the planner's move is stored beside the
                   // learner's (learner.expert_labels; see ExpertAction)
};

// An n-step return (NStep): ret = Σ_{k<m} γ^k r_{t+k} over the m ≤ n steps taken, the state
// of group `boot` bootstraps with factor `discount` = γ^m unless `done`.
struct NStepReturn {
  int64_t boot = 0;
  float ret = 0;
  float discount = 1;
  bool done = false;
  int steps = 1;
};

// Identifies one UAV-transition: group (ring slot of the step) and UAV slot.
struct TransitionId {
  int64_t group = 0;
  int uav = 0;
};

class TransitionStore {
 public:
  // `capacity` in UAV-transitions (rounded down to whole groups of `uavs`). `frame` only
  // says how EncodeLocal lays out the planes; the snapshots are the same for both frames.
  TransitionStore(int rows, int cols, int uavs, int64_t capacity, ObsKind kind,
                  world::ObsSpec frame = {}, bool move_steps = false, bool sized = false);

  // ---- writing (the training loop) ----
  // Decision phase: snapshot UAV `uav` of `env` right before env.Choose(uav, ...), so that
  // the targets of earlier UAVs are what it saw. Failed UAVs need not be staged.
  void Stage(const Env& env, int uav);
  // After env.Step(): commits the staged group with each UAV's action and reward, and the
  // episode flags. If the episode ended, also writes the final next-only group from `env`.
  void Commit(const Env& env);
  // Marks UAV `uav`'s staged transition as flown by the demonstrating planner (DAgger-style
  // labels, learner.expert_mix): between its Stage and the Commit.
  void MarkExpert(int uav);
  // Labels UAV `uav`'s staged transition with the demonstrating planner's move at that state,
  // whatever move the UAV flies (DAgger's labels on the learner's own states,
  // learner.expert_labels): between its Stage and the Commit.
  void Label(int uav, world::Move expert);
  // Keeps, beside UAV `uav`'s staged transition (a store made with move_steps), the steps more
  // than its label's (or demonstrated move's) that the planner foresaw after each move:
  // `extra[m]` >= 0 (stored up to kMaxExtraSteps), or -1 unknown. Between Stage and Commit;
  // a transition without them reads -1 for every move.
  void LabelSteps(int uav, const std::array<int, world::kNumMoves>& extra);
  static constexpr int kMaxExtraSteps = 14;

  // ---- reading (samplers, learners) ----
  int uavs() const { return uavs_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  ObsKind kind() const { return kind_; }
  const world::ObsSpec& frame() const { return frame_; }
  int local_size() const { return world::LocalObsSize(rows_, cols_, frame_); }
  int global_size() const { return world::GlobalObsSize(rows_, cols_, uavs_); }
  int64_t capacity_groups() const { return capacity_groups_; }
  // Groups that hold sampleable transitions: written, not final, next group written.
  int64_t num_transition_groups() const;
  int64_t num_transitions() const { return num_transition_groups() * uavs_; }
  bool IsTransitionGroup(int64_t group) const;
  // Uniform draws over the ring of agent experience (rejection over final groups, the newest
  // group and failed UAVs); the ring must hold at least one transition.
  int64_t SampleGroup(Rng& rng) const;
  TransitionId SampleShared(Rng& rng) const;        // any UAV's transition
  TransitionId SampleOwn(int uav, Rng& rng) const;  // UAV `uav`'s own transitions
  // The same, or false where UAV `uav` has none in the ring (a slot fleet.fly_min has not
  // flown yet); `out` is then untouched.
  bool TrySampleOwn(int uav, Rng& rng, TransitionId& out) const;

  // ---- demonstrations: the pinned prefix ----
  // Pins every group written so far (whole episodes: the last one must have ended) as
  // demonstrations; later writes ring over the rest of the capacity. Once, before any other.
  void Pin();
  int64_t pinned_groups() const { return pinned_; }
  int64_t num_demo_groups() const { return demo_groups_; }  // sampleable pinned groups
  bool IsDemo(int64_t group) const { return group < pinned_; }
  int64_t SampleDemoGroup(Rng& rng) const;  // uniform over the demonstration groups
  TransitionId SampleDemo(Rng& rng) const;  // uniform over their alive UAVs' transitions

  // Groups written into the ring since the store was made (never decreases; a learner that
  // keeps per-transition state, e.g. priorities, catches up on the groups written since).
  int64_t groups_committed() const { return committed_; }
  // The newest written group of the ring (its next group is not written yet); -1 when empty.
  int64_t newest_group() const;
  int64_t ring_begin() const { return pinned_; }

  // UAV `uav`'s n-step return from `group` (n ≥ 1): it stops after a step that ended the
  // episode or in which the UAV failed, and where the next group is not a transition yet.
  // With `cut_off_label` it also stops before a later step whose move is off its label
  // (OnLabel), so that the return sums the teacher's moves after the first (Watkins' cut,
  // with the labelling planner as the target policy; learner.n_step_cut).
  NStepReturn NStep(int64_t group, int uav, int n, float gamma, bool cut_off_label = false) const;
  // The same for the joint reward (sum over alive UAVs) and the episode's end; the cut
  // stops before a step in which any alive UAV's move is off its label.
  NStepReturn NStepJoint(int64_t group, int n, float gamma, bool cut_off_label = false) const;
  // Whether UAV `uav`'s move in `group` keeps to its label: true without one (not Expert),
  // for the labelled move itself, and for a move the planner foresaw finishing as soon
  // (ExtraSteps 0).
  bool OnLabel(int64_t group, int uav) const;
  bool Alive(int64_t group, int uav) const;
  int Action(int64_t group, int uav) const;
  bool Expert(int64_t group, int uav) const;  // MarkExpert'ed or Label'ed
  // The demonstrated move of an Expert transition: its own action, or the Label'ed move.
  // The action byte keeps the label as its offset from the action (bits 2-3), so that a
  // MarkExpert'ed or demonstrated transition, and any written before labels, reads offset 0.
  int ExpertAction(int64_t group, int uav) const;
  bool move_steps() const { return move_steps_; }
  bool sized() const { return sized_; }
  // The grid of a snapshot: the store's, or (sized) the one it was taken on.
  int Rows(int64_t group, int uav) const;
  int Cols(int64_t group, int uav) const;
  // The LabelSteps of move `move` of a transition: -1 unknown (or a store without them).
  int ExtraSteps(int64_t group, int uav, int move) const;
  float Reward(int64_t group, int uav) const;
  float JointReward(int64_t group) const;  // sum over alive UAVs
  bool Terminal(int64_t group) const;      // no bootstrap
  bool Last(int64_t group) const;          // the episode's last transition
  // No bootstrap for UAV `uav`'s own transition: Terminal(group), or the UAV failed in it.
  bool Terminal(int64_t group, int uav) const;
  int64_t Next(int64_t group) const;  // the next group (ring successor)

  // Encoders into caller-owned buffers (no allocation).
  void EncodeLocal(int64_t group, int uav, float* out) const;
  void EncodeGlobal(int64_t group, float* out, world::StateSpec spec = {}) const;
  // Legal-move mask of UAV `uav` in the snapshot: env.LegalMask(uav) when it was taken
  // (off-grid moves masked, and known obstacles where the rules mask them).
  uint8_t LegalMask(int64_t group, int uav) const;
  // The legal moves the UAV did not know to be blocked (world::SafeMoves on the snapshot).
  uint8_t SafeMask(int64_t group, int uav) const;

  // Bytes of storage per UAV-transition (excluding the final groups).
  static int64_t BytesPerTransition(int rows, int cols, int uavs, bool move_steps = false,
                                    bool sized = false, bool idle = false);

  // Serialisation for checkpoints (exact state, so a resumed run is identical).
  void Save(std::vector<uint8_t>& out) const;
  void Load(const uint8_t* data, size_t size, const std::string& source);

 private:
  struct Slot;  // offsets of one snapshot's fields
  uint8_t* Record(int64_t group, int uav);
  const uint8_t* Record(int64_t group, int uav) const;
  void WriteFinalGroup(const Env& env);
  void WriteGroup(const uint8_t* group);  // at head_, keeping written_ and final_groups_
  bool Written(int64_t group) const;
  // The snapshot as the view it was taken from (pointers into `others`, `targets`, `from`).
  world::LocalView View(int64_t group, int uav, Pos* others, Pos* targets, Pos* from) const;
  int64_t ring_groups() const { return capacity_groups_ - pinned_; }

  int rows_;
  int cols_;
  int cells_;
  int uavs_;
  ObsKind kind_;
  bool move_steps_ = false;
  bool sized_ = false;
  world::ObsSpec frame_;
  bool idle_ = false;  // frame_.Idle(): the records hold the idle steps
  int record_bytes_;
  int64_t capacity_groups_;
  int64_t pinned_ = 0;               // groups of the demonstration prefix
  int64_t demo_groups_ = 0;          // its transition groups (pinned, not final)
  int64_t committed_ = 0;            // ring groups written in total
  std::unique_ptr<uint8_t[]> data_;  // [group][uav][record]; pages touched on first write
  std::vector<uint8_t> staging_;     // one group
  std::vector<uint8_t> staged_;      // per UAV: staged since the last Commit
  int max_steps_ = 0;                // endurance in steps (from the first Stage)
  int64_t head_ = 0;                 // next group to write (in [pinned_, capacity))
  int64_t written_ = 0;              // ring groups written (saturates at the ring's size)
  int64_t final_groups_ = 0;         // kFinal groups among the written ones
};

}  // namespace sert::replay
