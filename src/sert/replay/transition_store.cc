// The compact ring buffer of transition_store.h (DESIGN.md §4, "Storage"): its layout in
// memory, which groups hold what, and each field of a stored transition read back. The bytes
// of one record are transition_record.h's; writing is transition_staging.cc, sampling
// transition_sampling.cc, n-step returns nstep_returns.cc, views and encodings
// transition_views.cc and the checkpoint format replay_checkpoint.cc.
#include "sert/replay/transition_store.h"

#include <cstring>
#include <limits>

#include "sert/core/error.h"
#include "sert/replay/transition_record.h"

namespace sert::replay {

using record::ActionOffset;
using record::FlagsOffset;
using record::kMaxSide;
using record::kNoSteps;
using record::RewardOffset;
using record::StepsOffset;

TransitionStore::TransitionStore(int rows, int cols, int uavs, int64_t capacity, ObsKind kind,
                                 world::ObsSpec frame, bool move_steps, bool sized)
    : rows_(rows),
      cols_(cols),
      cells_(rows * cols),
      uavs_(uavs),
      kind_(kind),
      move_steps_(move_steps),
      sized_(sized),
      frame_(frame),
      idle_(frame.Idle()) {
  if (rows < 1 || cols < 1 || rows > kMaxSide || cols > kMaxSide) {
    ThrowInput(
        "replay: a {}x{} grid does not fit the compact replay store (1 to {} cells per "
        "side)",
        rows, cols, kMaxSide);
  }
  if (uavs < 1 || uavs > world::kMaxUavs) {
    ThrowInput("replay: {} UAVs do not fit the compact replay store (1 to {})", uavs,
               world::kMaxUavs);
  }
  capacity_groups_ = capacity / uavs;
  if (capacity_groups_ < 2) {
    ThrowInput("replay.capacity = {} holds fewer than 2 steps of {} UAVs", capacity, uavs);
  }
  if (capacity_groups_ * uavs > std::numeric_limits<uint32_t>::max()) {
    ThrowInput("replay.capacity = {} exceeds {} UAV-transitions", capacity,
               std::numeric_limits<uint32_t>::max());
  }
  record_bytes_ = static_cast<int>(BytesPerTransition(rows, cols, uavs, move_steps, sized, idle_));
  // Default-initialised on purpose: pages are touched only when first written.
  data_.reset(new uint8_t[static_cast<size_t>(capacity_groups_ * uavs_ * record_bytes_)]);
  staging_.assign(static_cast<size_t>(uavs_ * record_bytes_), 0);
  staged_.assign(static_cast<size_t>(uavs_), 0);
}

int64_t TransitionStore::BytesPerTransition(int rows, int cols, int uavs, bool move_steps,
                                            bool sized, bool idle) {
  return static_cast<int64_t>(rows) * cols + 4 * static_cast<int64_t>(uavs) + 8 +
         (move_steps ? 2 : 0) + (sized ? 2 : 0) + (idle ? 1 : 0);
}

int TransitionStore::Rows(int64_t group, int uav) const {
  return sized_ ? Record(group, uav)[record::SizeOffset(cells_, uavs_, move_steps_)] : rows_;
}

int TransitionStore::Cols(int64_t group, int uav) const {
  return sized_ ? Record(group, uav)[record::SizeOffset(cells_, uavs_, move_steps_) + 1] : cols_;
}

uint8_t* TransitionStore::Record(int64_t group, int uav) {
  return data_.get() + (group * uavs_ + uav) * record_bytes_;
}

const uint8_t* TransitionStore::Record(int64_t group, int uav) const {
  return data_.get() + (group * uavs_ + uav) * record_bytes_;
}

// ---------------------------------------------------------------------------- the ring

bool TransitionStore::Written(int64_t group) const {
  if (group < 0 || group >= capacity_groups_) return false;
  return group < pinned_ || written_ == ring_groups() || group < head_;
}

int64_t TransitionStore::newest_group() const {
  if (written_ == 0) return -1;
  return pinned_ + (head_ - pinned_ - 1 + ring_groups()) % ring_groups();
}

int64_t TransitionStore::num_transition_groups() const {
  if (written_ == 0) return 0;
  const bool newest_final = (Record(newest_group(), 0)[FlagsOffset(cells_, uavs_)] & kFinal) != 0;
  return written_ - final_groups_ - (newest_final ? 0 : 1);
}

bool TransitionStore::IsTransitionGroup(int64_t group) const {
  if (!Written(group)) return false;
  if (group >= pinned_ && group == newest_group()) return false;
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kFinal) == 0;
}

int64_t TransitionStore::Next(int64_t group) const {
  if (group < pinned_) return group + 1;  // demonstrations end with a final group
  return pinned_ + (group - pinned_ + 1) % ring_groups();
}

// ---------------------------------------------------------------------------- fields

bool TransitionStore::Alive(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & kAlive) != 0;
}

int TransitionStore::Action(int64_t group, int uav) const {
  return Record(group, uav)[ActionOffset(cells_, uavs_)] & 3;
}

int TransitionStore::ExpertAction(int64_t group, int uav) const {
  const uint8_t byte = Record(group, uav)[ActionOffset(cells_, uavs_)];
  return ((byte & 3) + (byte >> 2 & 3)) & 3;
}

int TransitionStore::ExtraSteps(int64_t group, int uav, int move) const {
  if (!move_steps_) return -1;
  const uint8_t byte = Record(group, uav)[StepsOffset(cells_, uavs_) + move / 2];
  const int nibble = move % 2 == 0 ? byte & 0x0f : byte >> 4;
  return nibble == kNoSteps ? -1 : nibble;
}

bool TransitionStore::Expert(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & kExpert) != 0;
}

uint8_t TransitionStore::LegalMask(int64_t group, int uav) const {
  return static_cast<uint8_t>(Record(group, uav)[ActionOffset(cells_, uavs_)] >> 4);
}

float TransitionStore::Reward(int64_t group, int uav) const {
  float r = 0;
  std::memcpy(&r, Record(group, uav) + RewardOffset(cells_, uavs_), sizeof r);
  return r;
}

float TransitionStore::JointReward(int64_t group) const {
  float sum = 0;
  for (int u = 0; u < uavs_; ++u) {
    if (Alive(group, u)) sum += Reward(group, u);
  }
  return sum;
}

bool TransitionStore::Terminal(int64_t group) const {
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kTerminal) != 0;
}

bool TransitionStore::Last(int64_t group) const {
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kLast) != 0;
}

bool TransitionStore::Terminal(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & (kTerminal | kFailed)) != 0;
}

}  // namespace sert::replay
