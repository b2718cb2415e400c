// The CDM and position exchange through the UGV and peers (see map_merge.h; paper §3.1.1).
#include "sert/world/map_merge.h"

#include <algorithm>

#include "sert/world/sensing.h"

namespace sert::world {

void SharedKnowledge::Resize(int uavs, int cells) {
  uavs_ = uavs;
  cells_ = cells;
  const auto n = static_cast<size_t>(uavs);
  const auto c = static_cast<size_t>(cells);
  cdm_.assign(n * c, 0);
  self_cdm_.assign(n * c, 0);
  ugv_cdm_.assign(c, 0);
  known_pos_.assign(n * n, kNoPos);
  ugv_pos_.assign(n, kNoPos);
}

void SharedKnowledge::Reset() {
  std::fill(cdm_.begin(), cdm_.end(), 0);
  std::fill(self_cdm_.begin(), self_cdm_.end(), 0);
  std::fill(ugv_cdm_.begin(), ugv_cdm_.end(), 0);
  std::fill(known_pos_.begin(), known_pos_.end(), kNoPos);
  std::fill(ugv_pos_.begin(), ugv_pos_.end(), kNoPos);
}

void SharedKnowledge::KnowCovered(const GridMap& truth, int radius, Pos p,
                                  const std::vector<uint8_t>& alive) {
  // SenseAround writes its second map as its first: both point at the one CDM here.
  for (int i = 0; i < uavs_; ++i) {
    if (alive[static_cast<size_t>(i)] != 0) SenseAround(truth, radius, p, cdm(i), cdm(i), nullptr);
  }
  SenseAround(truth, radius, p, ugv_cdm_.data(), ugv_cdm_.data(), nullptr);
}

void SharedKnowledge::Exchange(const RadioLinks& links, const std::vector<uint8_t>& alive,
                               const std::vector<Pos>& pos, PredictionLayer& prediction) {
  const int n = uavs_;
  const auto cells = static_cast<size_t>(cells_);
  prediction.DropHeard(links, alive);
  auto believed = [&](int j) {  // the UGV's belief of UAV j's position
    const Pos p = prediction.pos(j);
    return p.Valid() ? p : ugv_pos_[static_cast<size_t>(j)];
  };
  // Everyone knows its own position.
  for (int i = 0; i < n; ++i) {
    known_pos_[PosIndex(i, i)] =
        alive[static_cast<size_t>(i)] ? pos[static_cast<size_t>(i)] : kNoPos;
  }
  for (int g = 0; g <= n; ++g) {
    // Members of group g (a group is named by its union-find root).
    int members[kMaxUavs];
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (links.group(i) == g) members[count++] = i;
    }
    const bool with_ugv = links.ugv_group() == g;
    if (count == 0 || (count == 1 && !with_ugv)) continue;
    if (prediction.used()) {
      prediction.MergeGroup(members, count, with_ugv, cdm_.data(), ugv_cdm_.data());
    } else {
      // Merge CDMs by element-wise max (paper §3.1.1) into the first member, then copy back.
      uint8_t* merged = with_ugv ? ugv_cdm_.data() : &cdm_[static_cast<size_t>(members[0]) * cells];
      for (int k = 0; k < count; ++k) {
        const uint8_t* src = &cdm_[static_cast<size_t>(members[k]) * cells];
        if (src == merged) continue;
        for (size_t c = 0; c < cells; ++c) merged[c] = std::max(merged[c], src[c]);
      }
      for (int k = 0; k < count; ++k) {
        uint8_t* dst = &cdm_[static_cast<size_t>(members[k]) * cells];
        if (dst != merged) std::copy(merged, merged + cells, dst);
      }
    }
    // Positions: members learn each other's; with the UGV, also its last-known positions.
    if (with_ugv) {
      for (int k = 0; k < count; ++k)
        ugv_pos_[static_cast<size_t>(members[k])] = pos[static_cast<size_t>(members[k])];
    }
    for (int a = 0; a < count; ++a) {
      const int i = members[a];
      for (int j = 0; j < n; ++j) {
        Pos& known = known_pos_[PosIndex(i, j)];
        if (links.group(j) == g) {
          known = pos[static_cast<size_t>(j)];
        } else if (with_ugv && believed(j).Valid()) {
          known = believed(j);
        }
      }
    }
  }
  // A failed UAV disappears from every view.
  for (int j = 0; j < n; ++j) {
    if (alive[static_cast<size_t>(j)] != 0) continue;
    ugv_pos_[static_cast<size_t>(j)] = kNoPos;
    for (int i = 0; i < n; ++i) known_pos_[PosIndex(i, j)] = kNoPos;
  }
  prediction.Broadcast(ugv_cdm_.data());
}

void SharedKnowledge::HandOver(int uav, const uint8_t* flags) {
  const auto cells = static_cast<size_t>(cells_);
  const uint8_t* own = &cdm_[Row(uav)];
  for (size_t c = 0; c < cells; ++c) {
    if (flags == nullptr || flags[c] == 0) ugv_cdm_[c] = std::max(ugv_cdm_[c], own[c]);
  }
}

void SharedKnowledge::Forget(int uav) {
  ugv_pos_[static_cast<size_t>(uav)] = kNoPos;
  for (int i = 0; i < uavs_; ++i) known_pos_[PosIndex(i, uav)] = kNoPos;
}

}  // namespace sert::world
