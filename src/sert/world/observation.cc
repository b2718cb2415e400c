// Observation encoders of DESIGN.md §3 (paper §3.2.1); see observation.h for the layout.
#include "sert/world/observation.h"

#include <algorithm>
#include <cstdlib>

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);

bool WithinRadius(Pos a, Pos b, int r) {
  return std::abs(a.row - b.row) <= r && std::abs(a.col - b.col) <= r;
}
}  // namespace

LocalView MakeLocalView(const Env& env, int uav, ObsKind kind, LocalScratch& scratch,
                        ObsFrame frame) {
  LocalView v;
  v.frame = frame;
  v.rows = env.rows();
  v.cols = env.cols();
  v.self = env.pos(uav);
  v.endurance_left = env.endurance_left();
  v.connected = env.connected(uav);
  const int n = env.num_uavs();
  if (kind == ObsKind::kLocal) {
    v.cdm = env.cdm(uav);
    for (int j = 0; j < n; ++j) {
      if (j == uav) continue;
      const Pos p = env.KnownPos(uav, j);
      if (p.Valid()) scratch.others[v.num_others++] = p;
    }
    for (int j = 0; j < uav; ++j) {
      const Pos t = env.PendingTarget(j);
      if (t.Valid() && env.Hears(uav, j)) scratch.targets[v.num_targets++] = t;
    }
  } else {
    // MADQN: what the UAV gathered itself; other UAVs only within sensing range.
    v.cdm = env.self_cdm(uav);
    const int r = env.world().config().fleet.sense_radius;
    for (int j = 0; j < n; ++j) {
      if (j == uav || !env.alive(j)) continue;
      if (WithinRadius(env.pos(j), v.self, r)) scratch.others[v.num_others++] = env.pos(j);
    }
    for (int j = 0; j < uav; ++j) {
      const Pos t = env.PendingTarget(j);
      if (t.Valid() && env.alive(j) && WithinRadius(env.pos(j), v.self, r)) {
        scratch.targets[v.num_targets++] = t;
      }
    }
  }
  v.others = scratch.others;
  v.targets = scratch.targets;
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
    const uint8_t* cdm = v.cdm + r * v.cols;
    for (int c = 0; c < v.cols; ++c) {
      grid[c] = 1.0f;
      covered[c] = cdm[c] == kCovered ? 1.0f : 0.0f;
      obstacles[c] = cdm[c] == kObstacle ? 1.0f : 0.0f;
    }
  }
  out[kLocalPlanes * cells] = v.endurance_left;
  out[kLocalPlanes * cells + 1] = v.connected ? 1.0f : 0.0f;
}

}  // namespace

void EncodeLocal(const LocalView& v, float* out) {
  if (v.frame == ObsFrame::kEgocentric) {
    EncodeEgocentric(v, out);
    return;
  }
  const int cells = v.rows * v.cols;
  std::fill(out, out + kLocalPlanes * cells, 0.0f);
  float* own = out;
  float* others = out + cells;
  float* targets = out + 2 * cells;
  float* covered = out + 3 * cells;
  float* obstacles = out + 4 * cells;
  own[v.self.row * v.cols + v.self.col] = 1.0f;
  for (int k = 0; k < v.num_others; ++k) others[v.others[k].row * v.cols + v.others[k].col] += 1.0f;
  for (int k = 0; k < v.num_targets; ++k) {
    targets[v.targets[k].row * v.cols + v.targets[k].col] += 1.0f;
  }
  for (int c = 0; c < cells; ++c) {
    covered[c] = v.cdm[c] == kCovered ? 1.0f : 0.0f;
    obstacles[c] = v.cdm[c] == kObstacle ? 1.0f : 0.0f;
  }
  out[kLocalPlanes * cells] = v.endurance_left;
  out[kLocalPlanes * cells + 1] = v.connected ? 1.0f : 0.0f;
}

void EncodeGlobal(const GlobalView& g, float* out) {
  const int cells = g.rows * g.cols;
  std::fill(out, out + (g.uavs + 2) * cells, 0.0f);
  for (int j = 0; j < g.uavs; ++j) {
    const Pos p = g.positions[j];
    if (p.Valid()) out[j * cells + p.row * g.cols + p.col] = 1.0f;
  }
  float* covered = out + g.uavs * cells;
  float* obstacles = covered + cells;
  for (int c = 0; c < cells; ++c) {
    covered[c] = g.cdm[c] == kCovered ? 1.0f : 0.0f;
    obstacles[c] = g.cdm[c] == kObstacle ? 1.0f : 0.0f;
  }
  out[(g.uavs + 2) * cells] = g.endurance_left;
}

}  // namespace sert::world
