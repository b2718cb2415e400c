// What the UAVs and the UGV know, and the exchange that merges it (DESIGN.md §2
// "Communication"; paper §3.1.1: "the CDMs are merged by taking the element-wise maximum").
// Each UAV holds its CDM (what it sensed, merged with what it heard) and its own map (what it
// sensed, never merged), and where it believes every other UAV is; the UGV holds its merged
// CDM and the positions it last heard. At each exchange the members of a group (radio_links.h)
// merge their CDMs by element-wise max, with the UGV's when the UGV is in the group, and
// learn each other's positions, and, with the UGV, the UGV's belief of the others (its
// prediction where it has one, prediction_layer.h). A failed or departed UAV leaves every
// view. With the prediction layer on, the merge of prediction_layer.h runs instead.
//
// The merge is incremental where it can be: the members of a group that merged last time hold
// one map, and since then each has written only the cells it sensed (Sense, SenseObstacle log
// them), so the group merges those cells alone. It merges whole maps when its members do not
// hold one map held by nobody else (a UAV rejoins, a group splits, the UGV docks a UAV, a
// prediction, a long log): the result is the same either way (tests compare both). On grids
// under kLoggedCells cells whole maps are cheaper than the log (bench/world_bench), so they
// merge whole maps unless told otherwise.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "sert/world/grid_map.h"
#include "sert/world/prediction_layer.h"
#include "sert/world/radio_links.h"
#include "sert/world/types.h"

namespace sert::world {

// How the exchange merges maps: logged cells on large grids (kAuto), or always whole maps
// (kFull), or logged cells on any grid (kLogged); the results are the same.
enum class MergeMode : uint8_t { kAuto, kFull, kLogged };

class SharedKnowledge {
 public:
  void Resize(int uavs, int cells);
  void Reset();  // a new episode: nothing known

  const uint8_t* cdm(int uav) const { return &cdm_[Row(uav)]; }
  const uint8_t* self_cdm(int uav) const { return &self_cdm_[Row(uav)]; }
  const uint8_t* ugv_cdm() const { return ugv_cdm_.data(); }
  Pos known_pos(int i, int j) const { return known_pos_[PosIndex(i, j)]; }
  Pos ugv_pos(int j) const { return ugv_pos_[static_cast<size_t>(j)]; }

  // UAV `uav` senses around `p` (sensing.h SenseAround) on the `truth` grid.
  void Sense(const GridMap& truth, int radius, int uav, Pos p, uint8_t* pred_flags);
  // UAV `uav` flew into the obstacle at cell `cell` (sensing.h SenseObstacle).
  void SenseObstacle(int uav, int cell, uint8_t* pred_flags);
  void set_merge_mode(MergeMode mode);
  // A number for the contents of UAV `uav`'s CDM, or -1: two UAVs' CDMs with one number >= 0
  // are equal, in this process, while neither is written (the members of a group after a
  // logged merge share one). Lets a reader of several maps reuse what it derived from one.
  int64_t map_id(int uav) const {
    const auto u = static_cast<size_t>(uav);
    return logging_ && sync_[u] >= 0 && log_count_[u] == 0 ? sync_[u] : -1;
  }

  // One exchange among the groups of `links`, the UAVs at `pos` (alive = 0: gone).
  void Exchange(const RadioLinks& links, const std::vector<uint8_t>& alive,
                const std::vector<Pos>& pos, PredictionLayer& prediction);
  // UAV `uav` docks at the UGV: the UGV reads its CDM, except the cells it holds from a
  // prediction (`pred_flags`, null: none).
  void HandOver(int uav, const uint8_t* pred_flags);
  // Cell `p` covered, with the obstacles within `radius` of it, in the CDM of every flying
  // UAV (`alive`) and the UGV, not in the UAVs' own maps (Env::PreCover).
  void KnowCovered(const GridMap& truth, int radius, Pos p, const std::vector<uint8_t>& alive);
  // UAV `uav` leaves every view now.
  void Forget(int uav);

 private:
  size_t Row(int uav) const { return static_cast<size_t>(uav) * static_cast<size_t>(cells_); }
  // Where UAV i's belief of UAV j's position is in known_pos_.
  size_t PosIndex(int i, int j) const {
    return static_cast<size_t>(i) * static_cast<size_t>(uavs_) + static_cast<size_t>(j);
  }

  uint8_t* cdm(int uav) { return &cdm_[Row(uav)]; }
  uint8_t* self_cdm(int uav) { return &self_cdm_[Row(uav)]; }
  // Notes cell `cell` written in UAV `uav`'s CDM since its last exchange.
  void Written(int uav, int cell);
  // Nobody holds a known map any more: the next exchanges merge whole maps.
  void Unsync();
  // Merges group `members` (and the UGV's map): only the logged cells when they hold one map
  // that nobody else holds, else whole maps; then they hold a map of their own.
  void MergeMaps(const int* members, int count, bool with_ugv);

  // The most cells a UAV's log holds; past it the UAV's next exchange merges whole maps.
  static constexpr int kLogCells = 512;
  // The grids from which kAuto logs.
  static constexpr int kLoggedCells = 4096;

  int uavs_ = 0;
  int cells_ = 0;
  MergeMode mode_ = MergeMode::kAuto;
  bool logging_ = false;  // whether this grid's exchanges merge logged cells
  // sync_[i]: the map UAV i holds, by the number of the merge that made it (-1: none), a
  // number no other merge of the process gives (NextSync); the UGV's in ugv_sync_. log_: per
  // UAV, the cells written since (log_count_ of them, past kLogCells: sync_ = -1).
  static int64_t NextSync();
  std::vector<int64_t> sync_;
  int64_t ugv_sync_ = -1;
  std::vector<int> log_;  // [i * kLogCells + k]
  std::vector<int> log_count_;
  // The logged merge's scratch: the cells it merges (each once: seen_[c] == stamp_) and their
  // merged values.
  std::vector<uint32_t> seen_;
  uint32_t stamp_ = 0;
  std::vector<int> touched_;
  std::vector<uint8_t> value_;
  std::vector<uint8_t> cdm_;       // [i * cells + c]
  std::vector<uint8_t> self_cdm_;  // [i * cells + c]
  std::vector<uint8_t> ugv_cdm_;
  std::vector<Pos> known_pos_;  // [i * N + j]
  std::vector<Pos> ugv_pos_;
};

}  // namespace sert::world
