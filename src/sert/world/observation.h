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
// The `window` frame has a size that does not depend on the grid, so one network serves
// 5 × 5 and 15 × 15 (a curriculum) and a step on a large grid costs what one on a small grid
// does (after Theile et al.'s local + global maps and Jonnarth et al.'s egocentric
// multi-scale maps), parameters window_radius R, coarse_block B, coarse_radius C:
//   fine window, (2R + 1)² cells centred on the UAV, 7 planes: 0 on the grid, 1 other UAVs
//     (count), 2 earlier targets (count), 3 covered, 4 known obstacle, 5 frontier distance
//     max(0, 1 − d / kFrontierScale) on cells that are on the grid and not known obstacles,
//     d the shortest-path distance (4-neighbour, through cells not known to be obstacles)
//     to the nearest cell not known to be covered (0 where none is reachable), 6 the share of
//     the work left (a Voronoi split by path distance): on each cell left to cover +1 when the
//     UAV is strictly nearer to it than every other UAV it knows of, −1 when another is
//     strictly nearer, 0 on a tie;
//   coarse window, (2C + 1)² blocks of B × B cells, block (0, 0) centred on the UAV, 3 planes:
//     0 share of the block's cells left to cover (on the grid, neither covered nor known
//     obstacle), 1 share off the grid or known obstacle, 2 other UAVs in the block (count);
//   scalars: endurance left, connected; per move (up, down, left, right) +1 when it leads
//     nearer the nearest cell left to cover, 0 as near, −1 farther, off the grid or into a
//     known obstacle; and the same per move for the nearest cell of the UAV's own share
//     (plane 6 ≥ 0; any cell left when it has none).
//   Size 7 (2R + 1)² + 3 (2C + 1)² + 10 (820 for R = C = 4). With the idle input one scalar
//   more: min(1, s / kIdleScale), s the steps since the UAV last entered a cell its CDM did
//   not show covered (Env::idle_steps), so a UAV that retraces covered cells does not see
//   the same input twice (our addition).
//   The distances are searched over the whole grid up to kWindowWholeSide cells a side. On
//   larger grids the searches run on the kWindowCropSide-cell crop around the UAV, which holds
//   both windows, and only the other UAVs inside it count for the share; the cells left
//   beyond the crop enter its frontier search at its border, at a distance a guide of
//   kGuideBlock-cell blocks estimates, so the move scalars still lead to far cells left.
// Global state S (the UGV's), the mixers' input, in one of two kinds:
//   grid (the paper's), size (N + 2) * cells + 1: one position plane per UAV slot (zero for a
//     failed UAV), covered and obstacle planes of the merged CDM, endurance left;
//   summary, size 3 G² + 3 N + 2 whatever the grid: the grid split into G × G blocks (row r
//     in block r·G / rows, so a grid of fewer than G rows leaves some blocks empty), 3 planes
//     of blocks: 0 share of the block's cells left to cover (neither covered nor known
//     obstacle), 1 share known obstacle, 2 UAVs in the block (count); per UAV slot: alive,
//     (row + 0.5) / rows, (col + 0.5) / cols (zeros for a failed UAV); scalars: endurance left,
//     share of the grid's cells left. A mixer on it flies any grid (our addition).
#pragma once

#include <cstdint>

#include "sert/world/env.h"
#include "sert/world/types.h"

namespace sert::world {

enum class ObsKind : uint8_t { kLocal, kLocalOnly };
enum class ObsFrame : uint8_t { kAbsolute, kEgocentric, kWindow };

// The frame with the window frame's parameters (ignored by the other frames). Converts from
// a bare ObsFrame, so `ObsFrame::kEgocentric` reads as a spec.
struct ObsSpec {
  ObsFrame frame = ObsFrame::kAbsolute;
  int window_radius = 4;    // R: fine window (2R + 1)²
  int coarse_block = 3;     // B: side of a coarse block in cells
  int coarse_radius = 4;    // C: coarse window (2C + 1)² blocks
  bool idle_input = false;  // window frame: the idle steps as one more scalar
  constexpr ObsSpec() = default;
  constexpr ObsSpec(ObsFrame f) : frame(f) {}  // NOLINT(google-explicit-constructor)
  constexpr ObsSpec(ObsFrame f, int r, int b, int c, bool idle = false)
      : frame(f), window_radius(r), coarse_block(b), coarse_radius(c), idle_input(idle) {}
  // Whether the observation holds the idle input (the window frame with idle_input).
  constexpr bool Idle() const { return frame == ObsFrame::kWindow && idle_input; }
  bool operator==(const ObsSpec&) const = default;
};

inline constexpr int kLocalPlanes = 5;
inline constexpr int kLocalScalars = 2;
inline constexpr int kWindowPlanes = 7;
inline constexpr int kCoarsePlanes = 3;
inline constexpr int kWindowScalars = 10;
// Within the window's scalars: the per-move steps toward the nearest cell left (up, down, left,
// right), then those toward the nearest cell of the UAV's share, then the idle input.
inline constexpr int kWindowNearestMoves = 2;
inline constexpr int kWindowShareMoves = 6;
inline constexpr float kFrontierScale = 32.0f;  // frontier distance in cells that reads as 0
inline constexpr float kIdleScale = 32.0f;      // idle steps that read as 1
// Grids up to kWindowWholeSide cells a side are searched whole; on larger ones the window
// frame's searches run on a crop of kWindowCropSide cells a side (or what the frame's windows
// need) centred on the UAV, with the cells left beyond it estimated by a guide of
// kGuideBlock-cell blocks (window_observation.cc).
inline constexpr int kWindowWholeSide = 64;
inline constexpr int kWindowCropSide = 32;
inline constexpr int kGuideBlock = 8;

inline int LocalPlaneCells(int rows, int cols, ObsFrame frame) {
  return frame == ObsFrame::kAbsolute ? rows * cols : (2 * rows - 1) * (2 * cols - 1);
}
// Where the window frame's scalars begin: after its fine and coarse planes.
inline int WindowScalarOffset(ObsSpec spec) {
  const int fine = 2 * spec.window_radius + 1;
  const int coarse = 2 * spec.coarse_radius + 1;
  return kWindowPlanes * fine * fine + kCoarsePlanes * coarse * coarse;
}
inline int LocalObsSize(int rows, int cols, ObsSpec spec = {}) {
  if (spec.frame == ObsFrame::kWindow) {
    return WindowScalarOffset(spec) + kWindowScalars + (spec.idle_input ? 1 : 0);
  }
  return kLocalPlanes * LocalPlaneCells(rows, cols, spec.frame) + kLocalScalars;
}
// Where the window frame's per-move scalars toward the nearest cell left to cover begin.
inline int WindowMoveScalarOffset(ObsSpec spec) {
  return WindowScalarOffset(spec) + kWindowNearestMoves;
}
enum class StateKind : uint8_t { kGrid, kSummary };
inline constexpr int kMaxStateBlocks = 32;
inline constexpr int kDefaultStateBlocks = 8;
struct StateSpec {
  StateKind kind = StateKind::kGrid;
  int blocks = kDefaultStateBlocks;  // G of the summary (ignored by the grid kind)
  bool operator==(const StateSpec&) const = default;
};

// The summary's layout: 3·G² block values, then kSummaryUavWidth values per UAV slot, then
// the two scalars (EncodeGlobal).
inline constexpr int kSummaryUavWidth = 3;
inline int SummaryUavOffset(StateSpec spec) { return 3 * spec.blocks * spec.blocks; }

inline int GlobalObsSize(int rows, int cols, int uavs, StateSpec spec = {}) {
  if (spec.kind == StateKind::kSummary) return SummaryUavOffset(spec) + kSummaryUavWidth * uavs + 2;
  return (uavs + 2) * rows * cols + 1;
}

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
  const Pos* target_from = nullptr;  // where the UAV of each target is (null: not known)
  float endurance_left = 1;
  bool connected = true;
  int idle_steps = 0;  // Env::idle_steps of the UAV (read by the window frame's idle input)
  ObsSpec frame;
  // Env::map_id of the CDM at `map_id_cdm`: an encoder may reuse what it derived from another
  // view with the same id, where cdm == map_id_cdm (a view whose cdm is replaced keeps none).
  int64_t map_id = -1;
  const uint8_t* map_id_cdm = nullptr;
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
  Pos target_from[kMaxUavs];
};

// The legal moves (`legal`, Env::LegalMask) that the UAV of `view` does not know to be blocked
// (DESIGN.md §2 "Moves"): a move into a known obstacle, onto the target an earlier UAV it
// hears chose this step, or into the cell of such a UAV whose target is the UAV's own cell (a
// swap). The planners avoid the same moves (planners/coordination.h); a learner may mask them
// (learner.safe_moves). Where every legal move is such a move, returns those not onto an earlier
// UAV's target (the UAV hovers either way, without blocking that UAV too), else `legal`.
uint8_t SafeMoves(const LocalView& view, uint8_t legal);

// The view of UAV `uav` in the current decision phase of `env`.
LocalView MakeLocalView(const Env& env, int uav, ObsKind kind, LocalScratch& scratch,
                        ObsSpec frame = {});
// The UGV's view; `positions` must hold N entries.
GlobalView MakeGlobalView(const Env& env, Pos* positions);

// Writes LocalObsSize(view.rows, view.cols, view.frame) floats.
void EncodeLocal(const LocalView& view, float* out);

// The window frame's part of EncodeLocal (window_observation.cc): view.frame is kWindow.
// On grids over kWindowWholeSide a side its searches run on a crop around the UAV.
void EncodeWindow(const LocalView& view, float* out);
// The same with the searches over the whole grid at any size: the reference the crop is
// checked against (slower on large grids).
void EncodeWindowWholeGrid(const LocalView& view, float* out);

// Shortest-path distance (4-neighbour, through cells not known to be obstacles) from every
// cell to the nearest cell not known to be covered, in `cdm`'s knowledge; -1 where none is
// reachable and on known obstacles. `dist` holds rows * cols entries. (The window frame's
// frontier plane.)
void FrontierDistances(int rows, int cols, const uint8_t* cdm, int* dist);
// Writes GlobalObsSize(view.rows, view.cols, view.uavs, spec) floats.
void EncodeGlobal(const GlobalView& view, float* out, StateSpec spec = {});

}  // namespace sert::world
