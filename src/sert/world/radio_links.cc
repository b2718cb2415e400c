// UGV and peer links and the exchange groups (see radio_links.h; DESIGN.md §2).
#include "sert/world/radio_links.h"

#include <cmath>

namespace sert::world {

void RadioLinks::Resize(int uavs) {
  connected_.assign(static_cast<size_t>(uavs), 0);
  group_.assign(static_cast<size_t>(uavs), 0);
}

void RadioLinks::Update(const World& world, int step, const std::vector<uint8_t>& alive,
                        const std::vector<Pos>& pos, const FaultSchedule& faults) {
  const auto& comms = world.config().comms;
  const int n = static_cast<int>(alive.size());
  ugv_cell_ = world.UgvCellAt(step);
  const double cell_m = world.cell_m();
  auto dist_m = [cell_m](Pos a, Pos b) {
    const double dr = a.row - b.row;
    const double dc = a.col - b.col;
    return std::sqrt(dr * dr + dc * dc) * cell_m;
  };
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    bool link = alive[u] != 0 && !faults.InLossWindow(i, step);
    if (link && comms.ugv_range_m > 0) link = dist_m(pos[u], ugv_cell_) <= comms.ugv_range_m;
    connected_[u] = link;
  }
  // Groups that exchange data this step: the UGV with every connected UAV (group 0), and
  // UAVs within peer range of each other, transitively (a union-find over the N UAVs and the UGV).
  int parent[kMaxUavs + 1];
  const int ugv = n;
  for (int k = 0; k <= n; ++k) parent[k] = k;
  auto find = [&parent](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](int a, int b) { parent[find(a)] = find(b); };
  for (int i = 0; i < n; ++i) {
    if (connected_[static_cast<size_t>(i)] != 0) unite(i, ugv);
  }
  if (comms.peer_range_m > 0) {
    // A comm-loss window silences the UAV's radio: no peer links either.
    for (int i = 0; i < n; ++i) {
      if (alive[static_cast<size_t>(i)] == 0 || faults.InLossWindow(i, step)) continue;
      for (int j = i + 1; j < n; ++j) {
        if (alive[static_cast<size_t>(j)] == 0 || faults.InLossWindow(j, step)) continue;
        if (dist_m(pos[static_cast<size_t>(i)], pos[static_cast<size_t>(j)]) <=
            comms.peer_range_m) {
          unite(i, j);
        }
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    group_[static_cast<size_t>(i)] = alive[static_cast<size_t>(i)] != 0 ? find(i) : -1;
  }
  ugv_group_ = find(ugv);
}

}  // namespace sert::world
