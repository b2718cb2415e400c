// The UGV's prediction layer (SERT-DQN+ shadowing; paper §4.5.2, DESIGN.md §5). The UGV may
// predict where a UAV it cannot hear flies (Env::Predict): the predicted cell is marked in
// that UAV's own layer and becomes the position of it the UGV broadcasts. At each exchange
// (map_merge.h) the UGV sends the UAVs it hears its CDM with the predicted cells of the UAVs
// it cannot hear marked covered, and the predicted positions in place of the last heard
// ones. Predictions never enter the UGV's own CDM nor travel back up in a UAV's upload: a
// cell a UAV holds only from a prediction is flagged (from_pred) and left out of its upload,
// peers pass on the prediction they last heard, and sensing the cell for real clears the
// flag. A UAV's layer is dropped at the first exchange where the UGV hears it again (or it
// has left), so its true CDM and position replace the prediction. Until the first Predict of
// an episode the layer is off and the exchange runs exactly as without it.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/world/radio_links.h"
#include "sert/world/types.h"

namespace sert::world {

class PredictionLayer {
 public:
  void Resize(int uavs, int cells);
  void Reset();  // a new episode: the layer is off
  bool used() const { return used_; }

  // UAV `uav` is predicted on cell index `cell` at `p`; the first call of an episode turns
  // the layer on with the broadcast starting from `ugv_cdm`.
  void Predict(int uav, int cell, Pos p, const uint8_t* ugv_cdm);
  // Drops UAV `uav`'s layer and predicted position now.
  void Clear(int uav);
  void ForgetPos(int uav) { pred_pos_[static_cast<size_t>(uav)] = kNoPos; }

  // At an exchange: the UAVs the UGV hears again (or that left) lose their layers.
  void DropHeard(const RadioLinks& links, const std::vector<uint8_t>& alive);
  // Merges the CDMs of one exchange group (`members`, with the UGV when `with_ugv`), the
  // UAVs' CDMs at `cdm` (uavs x cells) and the UGV's at `ugv_cdm`: true knowledge only goes
  // up; the UGV's predictions (with the UGV) or the predictions the members last heard
  // (without) come back as covered cells, flagged.
  void MergeGroup(const int* members, int count, bool with_ugv, uint8_t* cdm, uint8_t* ugv_cdm);
  // After an exchange: the broadcast is the UGV's CDM with every predicted cell covered.
  void Broadcast(const uint8_t* ugv_cdm);

  bool Predicted(int uav, int cell) const { return used_ && pred_[Index(uav, cell)] != 0; }
  Pos pos(int uav) const { return pred_pos_[static_cast<size_t>(uav)]; }
  // What the UGV broadcast at the last exchange (`ugv_cdm` while the layer is off).
  const uint8_t* broadcast_cdm(const uint8_t* ugv_cdm) const {
    return used_ ? broadcast_cdm_.data() : ugv_cdm;
  }
  bool FromPrediction(int uav, int cell) const {
    return used_ && from_pred_[Index(uav, cell)] != 0;
  }
  // UAV `uav`'s prediction flags per cell (null while the layer is off).
  uint8_t* flags(int uav) { return used_ ? &from_pred_[Index(uav, 0)] : nullptr; }
  const uint8_t* flags(int uav) const { return used_ ? &from_pred_[Index(uav, 0)] : nullptr; }

 private:
  size_t Index(int uav, int cell) const {
    return static_cast<size_t>(uav) * static_cast<size_t>(cells_) + static_cast<size_t>(cell);
  }

  int uavs_ = 0;
  int cells_ = 0;
  bool used_ = false;               // Predict was called in this episode
  std::vector<uint8_t> pred_;       // [j * cells + c]: the UGV predicts j covered c
  std::vector<Pos> pred_pos_;       // per UAV, kNoPos: no prediction
  std::vector<uint8_t> from_pred_;  // [i * cells + c]: c is covered in CDM_i by a prediction only
  std::vector<uint8_t> broadcast_cdm_;
  std::vector<uint8_t> merge_scratch_;
  std::vector<uint8_t> overlay_scratch_;
};

}  // namespace sert::world
