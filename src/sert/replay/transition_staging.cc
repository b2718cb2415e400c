// Writing the compact replay store (transition_store.h; DESIGN.md §4, "Storage"; paper
// Algorithm 1's "store the transition"): each UAV's snapshot staged in its decision phase, the
// labels the demonstrating planner adds to it, the group committed after the step with the
// actions, rewards and episode flags, the final next-only group of an episode, and the
// demonstration prefix pinned before any agent experience (DQfD).
#include <algorithm>
#include <cstring>
#include <limits>

#include "sert/core/error.h"
#include "sert/replay/transition_record.h"
#include "sert/replay/transition_store.h"

namespace sert::replay {

using record::ActionOffset;
using record::FlagsOffset;
using record::GetU16;
using record::kNoSteps;
using record::PutU16;
using record::Snapshot;
using record::StepsOffset;

void TransitionStore::Stage(const Env& env, int uav) {
  const bool fits = sized_ ? env.rows() <= rows_ && env.cols() <= cols_
                           : env.rows() == rows_ && env.cols() == cols_;
  if (!fits || env.num_uavs() != uavs_) {
    ThrowInput(
        "replay: the store holds {}{}x{} grids with {} UAVs, the environment has {}x{} "
        "with {}",
        sized_ ? "up to " : "", rows_, cols_, uavs_, env.rows(), env.cols(), env.num_uavs());
  }
  SERT_CHECK(uav >= 0 && uav < uavs_);
  const int max_steps = env.world().max_steps();
  if (max_steps > std::numeric_limits<uint16_t>::max()) {
    ThrowInput("replay: episodes of {} steps exceed the store's limit of {} steps", max_steps,
               std::numeric_limits<uint16_t>::max());
  }
  if (max_steps_ != 0 && max_steps != max_steps_) {
    ThrowInput(
        "replay: the scenario's endurance changed from {} to {} steps; one replay store "
        "serves one endurance",
        max_steps_, max_steps);
  }
  max_steps_ = max_steps;
  Snapshot(env, uav, kind_, cells_, {move_steps_, sized_, idle_},
           &staging_[static_cast<size_t>(uav * record_bytes_)]);
  staged_[static_cast<size_t>(uav)] = 1;
}

void TransitionStore::Commit(const Env& env) {
  const Slot slot = Slot::Of(cells_, uavs_);
  SERT_CHECK(std::find(staged_.begin(), staged_.end(), uint8_t{1}) != staged_.end());
  const int group_step = env.step() - 1;  // Step() has advanced the clock by one
  for (int i = 0; i < uavs_; ++i) {
    uint8_t* rec = &staging_[static_cast<size_t>(i * record_bytes_)];
    const world::UavStep& s = env.last_step(i);
    const bool staged = staged_[static_cast<size_t>(i)] != 0;
    if (staged) {
      SERT_CHECK(GetU16(rec + slot.step) == group_step);
    } else {
      // A failed UAV: any valid snapshot will do, it is never sampled nor merged.
      SERT_CHECK(!s.acted);
      Snapshot(env, i, kind_, cells_, {move_steps_, sized_, idle_}, rec);
      PutU16(rec + slot.step, static_cast<uint16_t>(group_step));
      rec[slot.flags] &= static_cast<uint8_t>(~kAlive);
    }
    const bool was_alive = (rec[slot.flags] & kAlive) != 0;
    const int action = s.acted ? static_cast<int>(s.action) : 0;
    // Staged by Label: bit 2 set, bits 0-1 the planner's move; committed as its offset from
    // the action flown (bits 2-3), so that offset 0 reads as the action itself.
    const uint8_t staged_byte = rec[slot.action];
    const int offset = (staged_byte & 4) != 0 ? ((staged_byte & 3) - action) & 3 : 0;
    rec[slot.action] = static_cast<uint8_t>((staged_byte & 0xf0) | offset << 2 | action);
    uint8_t flags = rec[slot.flags];
    if (env.terminal()) flags |= kTerminal;
    if (env.done()) flags |= kLast;
    if (was_alive && !env.alive(i)) flags |= kFailed;
    rec[slot.flags] = flags;
    const float reward = s.acted ? s.reward : 0.0f;
    std::memcpy(rec + slot.reward, &reward, sizeof reward);
  }
  WriteGroup(staging_.data());
  std::fill(staged_.begin(), staged_.end(), uint8_t{0});
  if (env.done()) WriteFinalGroup(env);
}

void TransitionStore::MarkExpert(int uav) {
  SERT_CHECK(uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  staging_[static_cast<size_t>(uav * record_bytes_ + FlagsOffset(cells_, uavs_))] |= kExpert;
}

void TransitionStore::Label(int uav, world::Move expert) {
  SERT_CHECK(uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  uint8_t* rec = &staging_[static_cast<size_t>(uav * record_bytes_)];
  rec[FlagsOffset(cells_, uavs_)] |= kExpert;
  uint8_t& action = rec[ActionOffset(cells_, uavs_)];
  action = static_cast<uint8_t>((action & 0xf0) | 4 | static_cast<int>(expert));
}

void TransitionStore::LabelSteps(int uav, const std::array<int, world::kNumMoves>& extra) {
  SERT_CHECK(move_steps_ && uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  uint8_t* at = &staging_[static_cast<size_t>(uav * record_bytes_ + StepsOffset(cells_, uavs_))];
  for (int m = 0; m < world::kNumMoves; ++m) {
    const int e = extra[static_cast<size_t>(m)];
    const auto nibble = static_cast<uint8_t>(e < 0 ? kNoSteps : std::min(e, kMaxExtraSteps));
    uint8_t& byte = at[m / 2];
    byte = m % 2 == 0 ? static_cast<uint8_t>((byte & 0xf0) | nibble)
                      : static_cast<uint8_t>((byte & 0x0f) | nibble << 4);
  }
}

void TransitionStore::WriteFinalGroup(const Env& env) {
  const Slot slot = Slot::Of(cells_, uavs_);
  for (int i = 0; i < uavs_; ++i) {
    uint8_t* rec = &staging_[static_cast<size_t>(i * record_bytes_)];
    Snapshot(env, i, kind_, cells_, {move_steps_, sized_, idle_}, rec);
    rec[slot.flags] |= kFinal;
  }
  WriteGroup(staging_.data());
}

void TransitionStore::WriteGroup(const uint8_t* group) {
  const int flags_at = FlagsOffset(cells_, uavs_);
  if (written_ == ring_groups() && (Record(head_, 0)[flags_at] & kFinal) != 0) {
    --final_groups_;
  }
  std::memcpy(Record(head_, 0), group, static_cast<size_t>(uavs_ * record_bytes_));
  if ((group[flags_at] & kFinal) != 0) ++final_groups_;
  head_ = pinned_ + (head_ - pinned_ + 1) % ring_groups();
  written_ = std::min(written_ + 1, ring_groups());
  ++committed_;
}

void TransitionStore::Pin() {
  const int flags_at = FlagsOffset(cells_, uavs_);
  if (pinned_ == 0 && committed_ > written_) {
    ThrowInput(
        "replay: the demonstrations ({} steps of {} UAV slots) overflow replay.capacity = {} "
        "UAV-transitions; raise it or lower learner.demo_episodes",
        committed_, uavs_, capacity_groups_ * uavs_);
  }
  if (pinned_ != 0 || committed_ != written_ || head_ != written_) {
    ThrowInput("replay: demonstrations must be pinned once, before any other experience");
  }
  if (written_ > 0 && (Record(head_ - 1, 0)[flags_at] & kFinal) == 0) {
    ThrowInput("replay: demonstrations must be whole episodes (the last one has not ended)");
  }
  if (capacity_groups_ - written_ < 2) {
    ThrowInput(
        "replay.capacity = {} UAV-transitions leaves no room beside {} demonstration steps of {} "
        "UAVs; raise it",
        capacity_groups_ * uavs_, written_, uavs_);
  }
  for (int64_t g = 0; g < written_; ++g) {
    for (int u = 0; u < uavs_; ++u) Record(g, u)[flags_at] |= kDemo;
  }
  pinned_ = written_;
  demo_groups_ = written_ - final_groups_;
  head_ = pinned_;
  written_ = 0;
  final_groups_ = 0;
  committed_ = 0;
}

}  // namespace sert::replay
