// Radio links (DESIGN.md §2 "Communication"; paper §3.1.1, §5.1). Each step, an alive UAV
// outside a comm-loss window links to the UGV when it is within comms.ugv_range_m of the
// UGV's cell (0: the whole area); with comms.peer_range_m > 0, alive UAVs outside loss
// windows within that range of each other link directly. The exchange groups are the
// connected components of those links (a union-find over N + 1 nodes, the UGV the last):
// UAV i hears UAV j when they share a group, and the UGV hears the UAVs of its own group.
#pragma once

#include <cstdint>
#include <vector>

#include "sert/world/faults.h"
#include "sert/world/types.h"
#include "sert/world/world.h"

namespace sert::world {

class RadioLinks {
 public:
  void Resize(int uavs);
  // This step's links and groups of the UAVs at `pos` (those with alive = 0 have none).
  void Update(const World& world, int step, const std::vector<uint8_t>& alive,
              const std::vector<Pos>& pos, const FaultSchedule& faults);

  bool connected(int uav) const { return connected_[static_cast<size_t>(uav)] != 0; }
  // The exchange group of UAV `uav` (-1: it has none) and the UGV's.
  int group(int uav) const { return group_[static_cast<size_t>(uav)]; }
  int ugv_group() const { return ugv_group_; }
  bool Hears(int i, int j) const {
    if (i == j) return true;
    return group(i) >= 0 && group(i) == group(j);
  }
  bool UgvHears(int j) const { return group(j) >= 0 && group(j) == ugv_group_; }
  Pos ugv_cell() const { return ugv_cell_; }

  // A UAV that fails loses its UGV link at once (its group goes at the next Update).
  void Disconnect(int uav) { connected_[static_cast<size_t>(uav)] = 0; }
  // A UAV that leaves the mission loses its link and its group now.
  void Drop(int uav) {
    connected_[static_cast<size_t>(uav)] = 0;
    group_[static_cast<size_t>(uav)] = -1;
  }

 private:
  std::vector<uint8_t> connected_;
  std::vector<int> group_;  // exchange group of each alive UAV (-1 failed)
  int ugv_group_ = 0;
  Pos ugv_cell_;
};

}  // namespace sert::world
