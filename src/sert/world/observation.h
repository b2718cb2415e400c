// Observation encoders (DESIGN.md §3; paper §3.2.1). Planes over the rows x cols grid,
// flattened row-major, float32, then a few scalars, written into caller-owned buffers
// without allocation. The encoders read views, so the same code serves the live Env and the
// compact snapshots of the replay buffer.
//
// Local state of UAV i (SERT-DQN, QMIX, VDN), size 5 * cells + 2:
//   plane 0 own position (one-hot), 1 other UAVs' positions as UAV i knows them (count per
//   cell), 2 targets chosen earlier in this step (count per cell), 3 covered cells of CDM_i,
//   4 known obstacles of CDM_i; scalars: fraction of endurance left, connected flag.
// MADQN's local-only variant has the same layout but reads the UAV's own CDM (never merged)
// and sees other UAVs (and their targets) only within sense_radius.
// Frames: the planes above are over the grid (`absolute`, DESIGN.md §3, the default).
// The `egocentric` frame writes the same planes over a (2·rows − 1) × (2·cols − 1) window
// centred on the UAV, so "the cell to my right is covered" is one input wherever the UAV is;
// its plane 0 marks the window cells that lie on the grid (the own position is the centre).
// Size 5 · (2·rows − 1)(2·cols − 1) + 2. An option of the learner (README "Learning").
// Global state S (the UGV's), size (N + 2) * cells + 1: one position plane per UAV slot (zero
// for a failed UAV), covered and obstacle planes of the merged CDM, endurance left.
#pragma once

#include <cstdint>

#include "sert/world/env.h"
#include "sert/world/types.h"

namespace sert::world {

enum class ObsKind : uint8_t { kLocal, kLocalOnly };
enum class ObsFrame : uint8_t { kAbsolute, kEgocentric };

inline constexpr int kLocalPlanes = 5;
inline constexpr int kLocalScalars = 2;

inline int LocalPlaneCells(int rows, int cols, ObsFrame frame) {
  return frame == ObsFrame::kAbsolute ? rows * cols : (2 * rows - 1) * (2 * cols - 1);
}
inline int LocalObsSize(int rows, int cols, ObsFrame frame = ObsFrame::kAbsolute) {
  return kLocalPlanes * LocalPlaneCells(rows, cols, frame) + kLocalScalars;
}
inline int GlobalObsSize(int rows, int cols, int uavs) { return (uavs + 2) * rows * cols + 1; }

// What one UAV's local observation is made of. Pointers are borrowed.
struct LocalView {
  int rows = 0;
  int cols = 0;
  const uint8_t* cdm = nullptr;  // rows * cols Cell values
  Pos self;
  const Pos* others = nullptr;  // positions of the other UAVs it knows of
  int num_others = 0;
  const Pos* targets = nullptr;  // targets chosen earlier this step that it can see
  int num_targets = 0;
  float endurance_left = 1;
  bool connected = true;
  ObsFrame frame = ObsFrame::kAbsolute;
};

struct GlobalView {
  int rows = 0;
  int cols = 0;
  int uavs = 0;
  const uint8_t* cdm = nullptr;    // the UGV's merged CDM
  const Pos* positions = nullptr;  // per UAV slot; kNoPos for a failed UAV
  float endurance_left = 1;
};

// Scratch for building a LocalView from an Env (no allocation).
struct LocalScratch {
  Pos others[kMaxUavs];
  Pos targets[kMaxUavs];
};

// The view of UAV `uav` in the current decision phase of `env`.
LocalView MakeLocalView(const Env& env, int uav, ObsKind kind, LocalScratch& scratch,
                        ObsFrame frame = ObsFrame::kAbsolute);
// The UGV's view; `positions` must hold N entries.
GlobalView MakeGlobalView(const Env& env, Pos* positions);

// Writes LocalObsSize(view.rows, view.cols, view.frame) floats.
void EncodeLocal(const LocalView& view, float* out);
void EncodeGlobal(const GlobalView& view, float* out);

}  // namespace sert::world
