// The fault schedule of one episode (DESIGN.md §2 "Faults", §5; paper §4.5, §5.7): scripted
// and randomly drawn comm-loss windows, and failures at a step or after a UAV has newly
// covered a number of cells; and, with fleet.fly_min, the UAVs grounded for the episode (never
// alive: a smaller fleet drawn per episode). A loss window [start, end) silences the UAV's radio
// (no UGV and no peer link, radio_links.h); a failed UAV leaves the mission for good (Env::Step).
#pragma once

#include <cstdint>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/scenario.h"

namespace sert::world {

class FaultSchedule {
 public:
  void Resize(int uavs);
  // Draws this episode's schedule for `uavs` UAVs over `horizon` steps from `rng`: the
  // scripted windows and failures first, then per UAV and step the random windows (one UAV's
  // windows do not overlap) and the random failure step; last, with `fly_min` in [1, uavs),
  // the number of UAVs that fly (uniform in [fly_min, uavs]) and which (a uniform subset).
  void Draw(const FaultConfig& faults, int uavs, int horizon, Rng& rng, int fly_min = 0);

  bool InLossWindow(int uav, int step) const;
  // Whether UAV `uav` fails at step `step`, having newly covered `new_cells` cells: both
  // conditions hold from the start on (`at_step = 0` and `after_cells = 0` fail the UAV
  // before its first move).
  bool FailsNow(int uav, int step, int new_cells) const {
    const int after = fail_after_cells_[static_cast<size_t>(uav)];
    const int at = fail_at_step_[static_cast<size_t>(uav)];
    return (after >= 0 && new_cells >= after) || (at >= 0 && step >= at);
  }
  // Per UAV: 1 unless it fails before its first move (the start layout check, start_layout.h).
  const std::vector<uint8_t>& flies() const { return flies_; }
  // Whether UAV `uav` is grounded for the episode (fleet.fly_min): it never flies.
  bool Grounded(int uav) const { return grounded_[static_cast<size_t>(uav)] != 0; }

 private:
  struct Window {
    int uav;
    int start;
    int end;
  };
  std::vector<Window> loss_windows_;
  std::vector<int> fail_at_step_;      // per UAV, -1 none
  std::vector<int> fail_after_cells_;  // per UAV, -1 none
  std::vector<uint8_t> flies_;
  std::vector<uint8_t> grounded_;
  std::vector<int> order_;  // scratch of the grounded draw
};

}  // namespace sert::world
