// The record codec of the compact replay store (transition_store.h; DESIGN.md §4, "Storage";
// paper §4.3-4.4): how one snapshot of one UAV slot is laid out in bytes. One record per
// (group, UAV slot), little-endian, `cells + 4 * uavs + 8` bytes (2 more in a store made with
// move steps):
//   [cells]     CDM bytes (merged env.cdm(i) for kLocal, env.self_cdm(i) for kLocalOnly)
//   [2 * uavs]  positions (row, col): slot i is the UAV's own true position, slot j what
//               UAV i's observation shows of UAV j; 255 = none
//   [2 * uavs]  targets chosen earlier in the step that UAV i sees (slots j < i); 255 = none
//   [2]         step of the group (uint16), giving endurance_left = 1 - step / max_steps
//   [1]         action byte: the move flown (bits 0-1), an expert label's offset from it
//               (bits 2-3), env.LegalMask(i) at snapshot time (bits 4-7)
//   [1]         SnapshotFlags
//   [4]         reward (float)
//   [2]         move steps (stores made with move_steps only): one nibble per move, 15 = unknown
//   [2]         rows and cols of the snapshot's grid (stores made with sized only: grids up to
//               the store's, the CDM in the first rows * cols bytes)
//   [1]         the UAV's idle steps, at most 255 (stores of a frame with the idle input
//               only; the input reads every count from kIdleScale on as the same)
// The snapshot stores what world/others_view.h says the UAV sees of the others, as
// world::MakeLocalView does, so that the views rebuilt from the bytes (transition_views.cc)
// equal the live ones exactly. Internal to replay/.
#pragma once

#include <cstdint>

#include "sert/replay/transition_store.h"

namespace sert::replay {

namespace record {

inline constexpr int kMaxSide = 255;  // positions are bytes; 255 means "none"
inline constexpr uint8_t kNoByte = 255;
inline constexpr int kMaxCells = kMaxSide * kMaxSide;
inline constexpr uint8_t kNoSteps = 15;  // a move's unknown steps nibble

// Field offsets inside one record.
inline int PosOffset(int cells) { return cells; }
inline int TargetOffset(int cells, int uavs) { return cells + 2 * uavs; }
inline int StepOffset(int cells, int uavs) { return cells + 4 * uavs; }
static_assert(world::kNumMoves == 4, "the action byte holds a move in 2 bits");
inline int ActionOffset(int cells, int uavs) { return cells + 4 * uavs + 2; }
inline int FlagsOffset(int cells, int uavs) { return cells + 4 * uavs + 3; }
inline int RewardOffset(int cells, int uavs) { return cells + 4 * uavs + 4; }
inline int StepsOffset(int cells, int uavs) { return cells + 4 * uavs + 8; }
inline int SizeOffset(int cells, int uavs, bool move_steps) {
  return cells + 4 * uavs + 8 + (move_steps ? 2 : 0);
}
inline int IdleOffset(int cells, int uavs, bool move_steps, bool sized) {
  return SizeOffset(cells, uavs, move_steps) + (sized ? 2 : 0);
}
static_assert(world::kIdleScale <= 255.0f, "the idle byte holds every count below the scale");

inline void PutPos(uint8_t* at, Pos p) {
  at[0] = p.Valid() ? static_cast<uint8_t>(p.row) : kNoByte;
  at[1] = p.Valid() ? static_cast<uint8_t>(p.col) : kNoByte;
}

inline Pos GetPos(const uint8_t* at) {
  if (at[0] == kNoByte) return world::kNoPos;
  return {static_cast<int16_t>(at[0]), static_cast<int16_t>(at[1])};
}

inline void PutU16(uint8_t* at, uint16_t v) {
  at[0] = static_cast<uint8_t>(v & 0xff);
  at[1] = static_cast<uint8_t>(v >> 8);
}

inline uint16_t GetU16(const uint8_t* at) {
  return static_cast<uint16_t>(at[0] | (static_cast<unsigned>(at[1]) << 8));
}

// The optional fields a store's records hold.
struct Fields {
  bool move_steps = false;
  bool sized = false;
  bool idle = false;
};

// Snapshot of UAV `uav` of `env` into `rec` (action, reward and episode flags left empty;
// move steps, when the store keeps them, unknown). `cells` is the store's grid; with `sized`
// the env's grid may be smaller and its size is written too.
void Snapshot(const Env& env, int uav, ObsKind kind, int cells, Fields fields, uint8_t* rec);

}  // namespace record

// Offsets of one snapshot's fields, for a store's grid and fleet.
struct TransitionStore::Slot {
  int positions;
  int targets;
  int step;
  int action;
  int flags;
  int reward;
  static Slot Of(int cells, int uavs) {
    return {record::PosOffset(cells),         record::TargetOffset(cells, uavs),
            record::StepOffset(cells, uavs),  record::ActionOffset(cells, uavs),
            record::FlagsOffset(cells, uavs), record::RewardOffset(cells, uavs)};
  }
};

}  // namespace sert::replay
