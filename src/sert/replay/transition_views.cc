// Decoding the compact replay store's snapshots (transition_store.h; DESIGN.md §3-4; paper §3.2.1's
// local and global states): a record rebuilt as the world::LocalView it was taken from, and the
// global state of a group rebuilt from its records (every UAV's true position, and the element-wise
// max of the alive UAVs' CDMs: the UGV's merged CDM whenever every UAV is connected, as in
// training), each on the grid its snapshot was taken on. The encodings of world/observation.h run
// on these views, so a batch's encodings equal the live ones exactly; nothing here allocates.
#include <algorithm>

#include "sert/core/error.h"
#include "sert/replay/transition_record.h"
#include "sert/replay/transition_store.h"

namespace sert::replay {

using record::GetPos;
using record::GetU16;
using record::kMaxCells;

world::LocalView TransitionStore::View(int64_t group, int uav, Pos* others, Pos* targets,
                                       Pos* from) const {
  const Slot slot = Slot::Of(cells_, uavs_);
  const uint8_t* rec = Record(group, uav);
  world::LocalView v;
  v.rows = Rows(group, uav);
  v.cols = Cols(group, uav);
  v.cdm = rec;
  v.self = GetPos(rec + slot.positions + 2 * uav);
  SERT_CHECK(v.self.Valid());
  for (int j = 0; j < uavs_; ++j) {
    if (j == uav) continue;
    const Pos p = GetPos(rec + slot.positions + 2 * j);
    if (p.Valid()) others[v.num_others++] = p;
  }
  for (int j = 0; j < uav; ++j) {
    const Pos t = GetPos(rec + slot.targets + 2 * j);
    if (!t.Valid()) continue;
    from[v.num_targets] = GetPos(rec + slot.positions + 2 * j);
    targets[v.num_targets++] = t;
  }
  v.others = others;
  v.targets = targets;
  v.target_from = from;
  v.endurance_left =
      1.0f - static_cast<float>(GetU16(rec + slot.step)) / static_cast<float>(max_steps_);
  v.connected = (rec[slot.flags] & kConnected) != 0;
  if (idle_) v.idle_steps = rec[record::IdleOffset(cells_, uavs_, move_steps_, sized_)];
  v.frame = frame_;
  return v;
}

void TransitionStore::EncodeLocal(int64_t group, int uav, float* out) const {
  Pos others[world::kMaxUavs];
  Pos targets[world::kMaxUavs];
  Pos from[world::kMaxUavs];
  world::EncodeLocal(View(group, uav, others, targets, from), out);
}

uint8_t TransitionStore::SafeMask(int64_t group, int uav) const {
  Pos others[world::kMaxUavs];
  Pos targets[world::kMaxUavs];
  Pos from[world::kMaxUavs];
  return world::SafeMoves(View(group, uav, others, targets, from), LegalMask(group, uav));
}

void TransitionStore::EncodeGlobal(int64_t group, float* out, world::StateSpec spec) const {
  const Slot slot = Slot::Of(cells_, uavs_);
  // The UGV's merged CDM, rebuilt as the max over the alive UAVs' CDMs.
  uint8_t merged[kMaxCells];
  Pos positions[world::kMaxUavs];
  const int rows = Rows(group, 0), cols = Cols(group, 0);  // one grid per group
  const int cells = rows * cols;
  SERT_CHECK(spec.kind != world::StateKind::kGrid || (rows == rows_ && cols == cols_));
  std::fill(merged, merged + cells, uint8_t{0});
  for (int u = 0; u < uavs_; ++u) {
    const uint8_t* rec = Record(group, u);
    if ((rec[slot.flags] & kAlive) == 0) {
      positions[u] = world::kNoPos;
      continue;
    }
    positions[u] = GetPos(rec + slot.positions + 2 * u);
    for (int c = 0; c < cells; ++c) merged[c] = std::max(merged[c], rec[c]);
  }
  world::GlobalView g;
  g.rows = rows;
  g.cols = cols;
  g.uavs = uavs_;
  g.cdm = merged;
  g.positions = positions;
  g.endurance_left = 1.0f - static_cast<float>(GetU16(Record(group, 0) + slot.step)) /
                                static_cast<float>(max_steps_);
  world::EncodeGlobal(g, out, spec);
}

}  // namespace sert::replay
