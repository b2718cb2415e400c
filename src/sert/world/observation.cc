// Observation encoders of DESIGN.md §3 (paper §3.2.1); see observation.h for the layout: the
// views of the live Env, the absolute and egocentric frames of the local state, the global
// state, and the safe moves of a view. The window frame is window_observation.cc.
#include "sert/world/observation.h"

#include <algorithm>

#include "sert/core/error.h"
#include "sert/world/others_view.h"

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);

// The covered and obstacle planes of `n` map cells, by bit arithmetic on the cell codes (0, 1,
// 2): no compare, no branch (the compare-and-select form compiled to two branches per cell).
static_assert(kCovered == 1 && kObstacle == 2, "covered = bit 0, obstacle = bit 1");
inline void MapPlanes(const uint8_t* __restrict cdm, int n, float* __restrict covered,
                      float* __restrict obstacles) {
  for (int c = 0; c < n; ++c) {
    const int code = cdm[c];
    covered[c] = static_cast<float>(code & 1);
    obstacles[c] = static_cast<float>(code >> 1);
  }
}
}  // namespace

LocalView MakeLocalView(const Env& env, int uav, ObsKind kind, LocalScratch& scratch,
                        ObsSpec frame) {
  LocalView v;
  v.frame = frame;
  v.rows = env.rows();
  v.cols = env.cols();
  v.self = env.pos(uav);
  v.endurance_left = env.endurance_left();
  v.connected = env.connected(uav);
  v.idle_steps = env.idle_steps(uav);
  // MADQN (kLocalOnly) reads what the UAV gathered itself; the others see the merged CDM.
  v.cdm = kind == ObsKind::kLocal ? env.cdm(uav) : env.self_cdm(uav);
  if (kind == ObsKind::kLocal) {
    v.map_id = env.map_id(uav);
    v.map_id_cdm = v.cdm;
  }
  SeeOthers(env, ObserverOf(kind), uav, scratch, v);
  return v;
}

GlobalView MakeGlobalView(const Env& env, Pos* positions) {
  GlobalView g;
  g.rows = env.rows();
  g.cols = env.cols();
  g.uavs = env.num_uavs();
  g.cdm = env.ugv_cdm();
  for (int j = 0; j < g.uavs; ++j) positions[j] = env.alive(j) ? env.UgvKnownPos(j) : kNoPos;
  g.positions = positions;
  g.endurance_left = env.endurance_left();
  return g;
}

namespace {

// The egocentric frame: grid cell (r, c) lands at window cell
// (r − self.row + rows − 1, c − self.col + cols − 1) of a (2·rows − 1) × (2·cols − 1) window.
void EncodeEgocentric(const LocalView& v, float* out) {
  const int wr = 2 * v.rows - 1;
  const int wc = 2 * v.cols - 1;
  const int cells = wr * wc;
  std::fill(out, out + kLocalPlanes * cells, 0.0f);
  const int dr = v.rows - 1 - v.self.row;
  const int dc = v.cols - 1 - v.self.col;
  auto at = [&](int plane, Pos p) -> float& {
    return out[plane * cells + (p.row + dr) * wc + (p.col + dc)];
  };
  for (int k = 0; k < v.num_others; ++k) at(1, v.others[k]) += 1.0f;
  for (int k = 0; k < v.num_targets; ++k) at(2, v.targets[k]) += 1.0f;
  for (int r = 0; r < v.rows; ++r) {
    float* grid = out + (r + dr) * wc + dc;
    float* covered = grid + 3 * cells;
    float* obstacles = grid + 4 * cells;
    std::fill(grid, grid + v.cols, 1.0f);
    MapPlanes(v.cdm + r * v.cols, v.cols, covered, obstacles);
  }
  out[kLocalPlanes * cells] = v.endurance_left;
  out[kLocalPlanes * cells + 1] = v.connected ? 1.0f : 0.0f;
}

}  // namespace

uint8_t SafeMoves(const LocalView& v, uint8_t legal) {
  uint8_t safe = 0;
  uint8_t uncontested = 0;  // moves onto no earlier UAV's target
  for (Move m : kAllMoves) {
    const int bit = 1 << static_cast<int>(m);
    if ((legal & bit) == 0) continue;
    const Pos q = Apply(v.self, m);
    bool blocked = v.cdm[q.row * v.cols + q.col] == kObstacle;
    bool contested = false;
    for (int k = 0; k < v.num_targets; ++k) {
      contested = contested || v.targets[k] == q;
      blocked = blocked || v.targets[k] == q ||
                (v.target_from != nullptr && v.target_from[k] == q && v.targets[k] == v.self);
    }
    if (!blocked) safe = static_cast<uint8_t>(safe | bit);
    if (!contested) uncontested = static_cast<uint8_t>(uncontested | bit);
  }
  // With no safe move the UAV hovers whatever it picks; a move onto an earlier UAV's target
  // would block that UAV as well (and, repeated, both for ever), so such moves come last.
  if (safe != 0) return safe;
  return uncontested != 0 ? uncontested : legal;
}

void EncodeLocal(const LocalView& v, float* out) {
  if (v.frame.frame == ObsFrame::kWindow) {
    EncodeWindow(v, out);
    return;
  }
  if (v.frame.frame == ObsFrame::kEgocentric) {
    EncodeEgocentric(v, out);
    return;
  }
  const int cells = v.rows * v.cols;
  // The three position planes start at zero; the two map planes are written whole.
  std::fill(out, out + 3 * cells, 0.0f);
  float* own = out;
  float* others = out + cells;
  float* targets = out + 2 * cells;
  own[v.self.row * v.cols + v.self.col] = 1.0f;
  for (int k = 0; k < v.num_others; ++k) others[v.others[k].row * v.cols + v.others[k].col] += 1.0f;
  for (int k = 0; k < v.num_targets; ++k) {
    targets[v.targets[k].row * v.cols + v.targets[k].col] += 1.0f;
  }
  MapPlanes(v.cdm, cells, out + 3 * cells, out + 4 * cells);
  out[kLocalPlanes * cells] = v.endurance_left;
  out[kLocalPlanes * cells + 1] = v.connected ? 1.0f : 0.0f;
}

namespace {

// The summary kind of EncodeGlobal (see observation.h).
void EncodeSummary(const GlobalView& g, int blocks, float* out) {
  SERT_CHECK(blocks >= 1 && blocks <= kMaxStateBlocks);
  const int planes = blocks * blocks;
  std::fill(out, out + 3 * planes, 0.0f);
  float* left = out;
  float* obstacle = out + planes;
  float* uavs = out + 2 * planes;
  int row_cells[kMaxStateBlocks] = {};
  int col_cells[kMaxStateBlocks] = {};
  for (int r = 0; r < g.rows; ++r) ++row_cells[r * blocks / g.rows];
  for (int c = 0; c < g.cols; ++c) ++col_cells[c * blocks / g.cols];
  int cells_left = 0;
  for (int r = 0; r < g.rows; ++r) {
    const int base = r * blocks / g.rows * blocks;
    const uint8_t* row = g.cdm + r * g.cols;
    for (int c = 0; c < g.cols; ++c) {
      const int b = base + c * blocks / g.cols;
      left[b] += row[c] == 0 ? 1.0f : 0.0f;
      obstacle[b] += static_cast<float>(row[c] >> 1);
      cells_left += row[c] == 0 ? 1 : 0;
    }
  }
  for (int by = 0; by < blocks; ++by) {
    for (int bx = 0; bx < blocks; ++bx) {
      const int n = row_cells[by] * col_cells[bx];
      if (n == 0) continue;
      left[by * blocks + bx] /= static_cast<float>(n);
      obstacle[by * blocks + bx] /= static_cast<float>(n);
    }
  }
  // The layout the per-UAV mixer slices (observation.h): SummaryUavOffset, kSummaryUavWidth.
  static_assert(kSummaryUavWidth == 3, "a slot is alive, row, column");
  float* slots = out + SummaryUavOffset({StateKind::kSummary, blocks});
  for (int j = 0; j < g.uavs; ++j) {
    const Pos p = g.positions[j];
    float* slot = slots + kSummaryUavWidth * j;
    if (!p.Valid()) {
      slot[0] = slot[1] = slot[2] = 0.0f;
      continue;
    }
    uavs[p.row * blocks / g.rows * blocks + p.col * blocks / g.cols] += 1.0f;
    slot[0] = 1.0f;
    slot[1] = (static_cast<float>(p.row) + 0.5f) / static_cast<float>(g.rows);
    slot[2] = (static_cast<float>(p.col) + 0.5f) / static_cast<float>(g.cols);
  }
  float* scalars = slots + kSummaryUavWidth * g.uavs;
  scalars[0] = g.endurance_left;
  scalars[1] = static_cast<float>(cells_left) / static_cast<float>(g.rows * g.cols);
}

}  // namespace

void EncodeGlobal(const GlobalView& g, float* out, StateSpec spec) {
  if (spec.kind == StateKind::kSummary) {
    EncodeSummary(g, spec.blocks, out);
    return;
  }
  const int cells = g.rows * g.cols;
  std::fill(out, out + (g.uavs + 2) * cells, 0.0f);
  for (int j = 0; j < g.uavs; ++j) {
    const Pos p = g.positions[j];
    if (p.Valid()) out[j * cells + p.row * g.cols + p.col] = 1.0f;
  }
  MapPlanes(g.cdm, cells, out + g.uavs * cells, out + (g.uavs + 1) * cells);
  out[(g.uavs + 2) * cells] = g.endurance_left;
}

}  // namespace sert::world
