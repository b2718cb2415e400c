// Reward presets and the map-independent cross-field checks of ScenarioConfig.
#include "sert/world/scenario.h"

#include "sert/core/error.h"

namespace sert::world {

RewardConfig RewardPreset(const std::string& name) {
  RewardConfig r;  // the member defaults are the paper's table (DESIGN.md §2)
  r.preset = name;
  if (name == "shaped") {
    // Dense progress signal: every new cell pays, not only at k = K_f.
    r.new_cell = 1.0;
    r.new_cell_last = 1.0;
    r.step = -0.1;
  } else if (name != "paper") {
    ThrowInput("unknown reward preset '{}' (expected paper or shaped)", name);
  }
  return r;
}

void ValidateScenario(const ScenarioConfig& cfg) {
  const auto& r = cfg.rewards;
  if (r.preset != "custom") {
    const RewardConfig p = RewardPreset(r.preset);
    auto check = [&](const char* key, double got, double want) {
      if (got != want) {
        ThrowInput(
            "config error: rewards.{} = {} differs from preset '{}' ({}); set rewards.preset = "
            "\"custom\" to use your own table",
            key, got, r.preset, want);
      }
    };
    check("new_cell", r.new_cell, p.new_cell);
    check("new_cell_last", r.new_cell_last, p.new_cell_last);
    check("overlap", r.overlap, p.overlap);
    check("overlap_last", r.overlap_last, p.overlap_last);
    check("collision", r.collision, p.collision);
    check("collision_last", r.collision_last, p.collision_last);
    check("step", r.step, p.step);
  }
  if (cfg.fleet.fly_min > cfg.fleet.uavs) {
    ThrowInput("config error: fleet.fly_min = {} exceeds fleet.uavs = {} (0 flies them all)",
               cfg.fleet.fly_min, cfg.fleet.uavs);
  }
  const auto& f = cfg.faults;
  if (f.random_comm_loss_min_steps > f.random_comm_loss_max_steps) {
    ThrowInput(
        "config error: faults.random_comm_loss_min_steps = {} exceeds "
        "faults.random_comm_loss_max_steps = {}",
        f.random_comm_loss_min_steps, f.random_comm_loss_max_steps);
  }
  for (size_t k = 0; k < f.comm_loss.size(); ++k) {
    const auto& w = f.comm_loss[k];
    if (w.end_step <= w.start_step) {
      ThrowInput("config error: faults.comm_loss[{}]: end_step = {} must exceed start_step = {}", k,
                 w.end_step, w.start_step);
    }
  }
  for (size_t k = 0; k < f.failure.size(); ++k) {
    const auto& s = f.failure[k];
    if ((s.at_step >= 0) == (s.after_cells >= 0)) {
      ThrowInput("config error: faults.failure[{}]: set exactly one of at_step and after_cells", k);
    }
  }
  if (!cfg.comms.ugv_cell.empty() && cfg.comms.ugv_cell.size() != 2) {
    ThrowInput("config error: comms.ugv_cell must be [row, col] or empty, got {} numbers",
               cfg.comms.ugv_cell.size());
  }
}

}  // namespace sert::world
