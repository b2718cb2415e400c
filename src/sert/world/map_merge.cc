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
  sync_.assign(n, -1);
  log_.assign(n * kLogCells, 0);
  log_count_.assign(n, 0);
  seen_.assign(c, 0);
  stamp_ = 0;
  touched_.assign(n * kLogCells, 0);
  value_.assign(c, 0);
  set_merge_mode(mode_);
}

void SharedKnowledge::set_merge_mode(MergeMode mode) {
  mode_ = mode;
  logging_ = mode == MergeMode::kLogged || (mode == MergeMode::kAuto && cells_ >= kLoggedCells);
  Unsync();
}

int64_t SharedKnowledge::NextSync() {
  static std::atomic<int64_t> next{0};
  return next.fetch_add(1, std::memory_order_relaxed);
}

void SharedKnowledge::Unsync() {
  std::fill(sync_.begin(), sync_.end(), -1);
  std::fill(log_count_.begin(), log_count_.end(), 0);
  ugv_sync_ = -1;
}

void SharedKnowledge::Written(int uav, int cell) {
  const auto u = static_cast<size_t>(uav);
  if (sync_[u] < 0) return;  // its next merge is a whole one anyway (always without logging_)
  int& count = log_count_[u];
  if (count == kLogCells) {
    sync_[u] = -1;
    count = 0;
    return;
  }
  log_[u * kLogCells + static_cast<size_t>(count++)] = cell;
}

void SharedKnowledge::Sense(const GridMap& truth, int radius, int uav, Pos p,
                            uint8_t* pred_flags) {
  SenseAround(truth, radius, p, cdm(uav), self_cdm(uav), pred_flags);
  const int rows = truth.rows(), cols = truth.cols();
  for (int r = std::max(0, p.row - radius); r <= std::min(rows - 1, p.row + radius); ++r) {
    for (int c = std::max(0, p.col - radius); c <= std::min(cols - 1, p.col + radius); ++c) {
      Written(uav, r * cols + c);
    }
  }
}

void SharedKnowledge::SenseObstacle(int uav, int cell, uint8_t* pred_flags) {
  world::SenseObstacle(cell, cdm(uav), self_cdm(uav), pred_flags);
  Written(uav, cell);
}

void SharedKnowledge::MergeMaps(const int* members, int count, bool with_ugv) {
  const auto cells = static_cast<size_t>(cells_);
  const int64_t held = with_ugv ? ugv_sync_ : sync_[static_cast<size_t>(members[0])];
  bool logged = logging_ && held >= 0;
  for (int k = 0; k < count && logged; ++k) logged = sync_[static_cast<size_t>(members[k])] == held;
  if (logged) {  // nobody outside the group may hold that map
    int holders = ugv_sync_ == held ? 1 : 0;
    for (int i = 0; i < uavs_; ++i) holders += sync_[static_cast<size_t>(i)] == held ? 1 : 0;
    logged = holders == count + (with_ugv ? 1 : 0);
  }
  uint8_t* ugv = with_ugv ? ugv_cdm_.data() : nullptr;
  if (logged) {
    // One map before the writes, so only the logged cells can differ. With the UGV, its map
    // still holds that map's value there (it writes only through merges and hand-overs, which
    // end the sharing), so the max of it and the writers' values is the max over the group.
    if (++stamp_ == 0) {  // wrapped: clear the old marks once
      std::fill(seen_.begin(), seen_.end(), 0u);
      stamp_ = 1;
    }
    int touched = 0;
    for (int a = 0; a < count; ++a) {
      const auto u = static_cast<size_t>(members[a]);
      const int* log = &log_[u * kLogCells];
      const uint8_t* row = &cdm_[Row(members[a])];
      for (int k = 0; k < log_count_[u]; ++k) {
        const auto c = static_cast<size_t>(log[k]);
        if (seen_[c] != stamp_) {
          seen_[c] = stamp_;
          touched_[static_cast<size_t>(touched++)] = log[k];
          value_[c] = ugv != nullptr ? std::max(ugv[c], row[c]) : row[c];
        } else {
          value_[c] = std::max(value_[c], row[c]);
        }
      }
    }
    if (ugv == nullptr) {  // no unwritten copy to read the old value from: read every member
      for (int t = 0; t < touched; ++t) {
        const auto c = static_cast<size_t>(touched_[static_cast<size_t>(t)]);
        for (int b = 0; b < count; ++b) value_[c] = std::max(value_[c], cdm_[Row(members[b]) + c]);
      }
      for (int b = 0; b < count; ++b) {
        uint8_t* row = &cdm_[Row(members[b])];
        for (int t = 0; t < touched; ++t) {
          const auto c = static_cast<size_t>(touched_[static_cast<size_t>(t)]);
          row[c] = value_[c];
        }
      }
    } else {
      // A cell whose merged value is the UGV's old one differs at most in its writers' rows;
      // only the others (a new cell covered, an obstacle found) go to every member. (Sensing
      // only raises a cell's value, so the writers' rows already hold it; they are set anyway,
      // so that the merge stays exact for any write.)
      int changed = 0;
      for (int t = 0; t < touched; ++t) {
        const int c = touched_[static_cast<size_t>(t)];
        if (value_[static_cast<size_t>(c)] != ugv[c]) touched_[static_cast<size_t>(changed++)] = c;
      }
      for (int a = 0; a < count; ++a) {
        const auto u = static_cast<size_t>(members[a]);
        const int* log = &log_[u * kLogCells];
        uint8_t* row = &cdm_[Row(members[a])];
        for (int k = 0; k < log_count_[u]; ++k) row[log[k]] = value_[static_cast<size_t>(log[k])];
      }
      for (int b = -1; b < count; ++b) {
        uint8_t* row = b < 0 ? ugv : &cdm_[Row(members[b])];
        for (int t = 0; t < changed; ++t) {
          const auto c = static_cast<size_t>(touched_[static_cast<size_t>(t)]);
          row[c] = value_[c];
        }
      }
    }
  } else {
    // Merge CDMs by element-wise max (paper §3.1.1) into the first member, then copy back.
    uint8_t* merged = ugv != nullptr ? ugv : &cdm_[Row(members[0])];
    for (int k = 0; k < count; ++k) {
      const uint8_t* src = &cdm_[Row(members[k])];
      if (src == merged) continue;
      for (size_t c = 0; c < cells; ++c) merged[c] = std::max(merged[c], src[c]);
    }
    for (int k = 0; k < count; ++k) {
      uint8_t* dst = &cdm_[Row(members[k])];
      if (dst != merged) std::copy(merged, merged + cells, dst);
    }
  }
  // A new number even for a logged merge: the number names the contents (map_id).
  const int64_t now = logging_ ? NextSync() : -1;
  for (int k = 0; k < count; ++k) {
    sync_[static_cast<size_t>(members[k])] = now;
    log_count_[static_cast<size_t>(members[k])] = 0;
  }
  if (with_ugv) ugv_sync_ = now;
}

void SharedKnowledge::Reset() {
  std::fill(cdm_.begin(), cdm_.end(), 0);
  std::fill(self_cdm_.begin(), self_cdm_.end(), 0);
  std::fill(ugv_cdm_.begin(), ugv_cdm_.end(), 0);
  std::fill(known_pos_.begin(), known_pos_.end(), kNoPos);
  std::fill(ugv_pos_.begin(), ugv_pos_.end(), kNoPos);
  Unsync();
}

void SharedKnowledge::KnowCovered(const GridMap& truth, int radius, Pos p,
                                  const std::vector<uint8_t>& alive) {
  // SenseAround writes its second map as its first: both point at the one CDM here.
  for (int i = 0; i < uavs_; ++i) {
    if (alive[static_cast<size_t>(i)] != 0) SenseAround(truth, radius, p, cdm(i), cdm(i), nullptr);
  }
  SenseAround(truth, radius, p, ugv_cdm_.data(), ugv_cdm_.data(), nullptr);
  Unsync();
}

void SharedKnowledge::Exchange(const RadioLinks& links, const std::vector<uint8_t>& alive,
                               const std::vector<Pos>& pos, PredictionLayer& prediction) {
  const int n = uavs_;
  prediction.DropHeard(links, alive);
  // A UAV out of every group (failed, departed) holds no map the others need to match.
  for (int i = 0; i < n; ++i) {
    if (links.group(i) < 0) sync_[static_cast<size_t>(i)] = -1;
  }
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
      Unsync();
    } else {
      MergeMaps(members, count, with_ugv);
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
  ugv_sync_ = -1;  // the UGV's map changed outside any merge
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
