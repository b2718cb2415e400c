// The UGV's prediction layer (see prediction_layer.h; paper §4.5.2).
#include "sert/world/prediction_layer.h"

#include <algorithm>

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
}  // namespace

void PredictionLayer::Resize(int uavs, int cells) {
  uavs_ = uavs;
  cells_ = cells;
  const auto n = static_cast<size_t>(uavs);
  const auto c = static_cast<size_t>(cells);
  pred_.assign(n * c, 0);
  pred_pos_.assign(n, kNoPos);
  from_pred_.assign(n * c, 0);
  broadcast_cdm_.assign(c, 0);
  merge_scratch_.assign(c, 0);
  overlay_scratch_.assign(c, 0);
}

void PredictionLayer::Reset() {
  if (!used_) return;
  used_ = false;
  std::fill(pred_.begin(), pred_.end(), 0);
  std::fill(pred_pos_.begin(), pred_pos_.end(), kNoPos);
  std::fill(from_pred_.begin(), from_pred_.end(), 0);
}

void PredictionLayer::Predict(int uav, int cell, Pos p, const uint8_t* ugv_cdm) {
  if (!used_) {
    used_ = true;
    std::copy(ugv_cdm, ugv_cdm + cells_, broadcast_cdm_.begin());
  }
  pred_[static_cast<size_t>(uav) * static_cast<size_t>(cells_) + static_cast<size_t>(cell)] = 1;
  pred_pos_[static_cast<size_t>(uav)] = p;
}

void PredictionLayer::Clear(int uav) {
  const auto u = static_cast<size_t>(uav);
  if (used_) std::fill_n(&pred_[u * static_cast<size_t>(cells_)], cells_, 0);
  pred_pos_[u] = kNoPos;
}

void PredictionLayer::DropHeard(const RadioLinks& links, const std::vector<uint8_t>& alive) {
  if (!used_) return;
  const auto cells = static_cast<size_t>(cells_);
  // A UAV the UGV hears again (or that left) replaces its prediction with the truth.
  for (int j = 0; j < uavs_; ++j) {
    const auto v = static_cast<size_t>(j);
    if (alive[v] != 0 && links.group(j) != links.ugv_group()) continue;
    std::fill(&pred_[v * cells], &pred_[v * cells] + cells, 0);
    pred_pos_[v] = kNoPos;
  }
}

void PredictionLayer::MergeGroup(const int* members, int count, bool with_ugv, uint8_t* cdm,
                                 uint8_t* ugv_cdm) {
  const auto cells = static_cast<size_t>(cells_);
  uint8_t* merged = merge_scratch_.data();
  uint8_t* overlay = overlay_scratch_.data();
  // True knowledge only: a cell a member holds from a prediction does not travel upward.
  if (with_ugv) {
    std::copy(ugv_cdm, ugv_cdm + cells, merged);
  } else {
    std::fill(merged, merged + cells, 0);
  }
  std::fill(overlay, overlay + cells, 0);
  for (int k = 0; k < count; ++k) {
    const size_t base = static_cast<size_t>(members[k]) * cells;
    const uint8_t* src = &cdm[base];
    const uint8_t* flags = &from_pred_[base];
    for (size_t c = 0; c < cells; ++c) {
      if (flags[c] != 0) {
        overlay[c] = 1;  // peers pass on the prediction they last heard
      } else {
        merged[c] = std::max(merged[c], src[c]);
      }
    }
  }
  if (with_ugv) {
    std::copy(merged, merged + cells, ugv_cdm);
    // The UGV's current predictions replace whatever its members heard before.
    std::fill(overlay, overlay + cells, 0);
    for (int j = 0; j < uavs_; ++j) {
      const uint8_t* layer = &pred_[static_cast<size_t>(j) * cells];
      for (size_t c = 0; c < cells; ++c) overlay[c] |= layer[c];
    }
  }
  for (int k = 0; k < count; ++k) {
    const size_t base = static_cast<size_t>(members[k]) * cells;
    uint8_t* dst = &cdm[base];
    uint8_t* flags = &from_pred_[base];
    for (size_t c = 0; c < cells; ++c) {
      const bool predicted = overlay[c] != 0 && merged[c] == 0;
      dst[c] = predicted ? kCovered : merged[c];
      flags[c] = predicted ? 1 : 0;
    }
  }
}

void PredictionLayer::Broadcast(const uint8_t* ugv_cdm) {
  if (!used_) return;
  const auto cells = static_cast<size_t>(cells_);
  std::copy(ugv_cdm, ugv_cdm + cells, broadcast_cdm_.begin());
  for (int j = 0; j < uavs_; ++j) {
    const uint8_t* layer = &pred_[static_cast<size_t>(j) * cells];
    for (size_t c = 0; c < cells; ++c) {
      if (layer[c] != 0 && broadcast_cdm_[c] == 0) broadcast_cdm_[c] = kCovered;
    }
  }
}

}  // namespace sert::world
