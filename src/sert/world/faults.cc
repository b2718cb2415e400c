// The episode's fault schedule (see faults.h; DESIGN.md §5).
#include "sert/world/faults.h"

#include <algorithm>

namespace sert::world {

void FaultSchedule::Resize(int uavs) {
  const auto n = static_cast<size_t>(uavs);
  fail_at_step_.assign(n, -1);
  fail_after_cells_.assign(n, -1);
  flies_.assign(n, 1);
  grounded_.assign(n, 0);
  order_.assign(n, 0);
}

void FaultSchedule::Draw(const FaultConfig& f, int uavs, int horizon, Rng& rng, int fly_min) {
  loss_windows_.clear();
  std::fill(fail_at_step_.begin(), fail_at_step_.end(), -1);
  std::fill(fail_after_cells_.begin(), fail_after_cells_.end(), -1);
  for (const auto& w : f.comm_loss) loss_windows_.push_back({w.uav, w.start_step, w.end_step});
  for (const auto& s : f.failure) {
    auto& at = fail_at_step_[static_cast<size_t>(s.uav)];
    auto& after = fail_after_cells_[static_cast<size_t>(s.uav)];
    if (s.at_step >= 0) at = at < 0 ? s.at_step : std::min(at, s.at_step);
    if (s.after_cells >= 0) after = after < 0 ? s.after_cells : std::min(after, s.after_cells);
  }
  if (f.random_comm_loss_rate > 0) {
    const int span = f.random_comm_loss_max_steps - f.random_comm_loss_min_steps + 1;
    for (int i = 0; i < uavs; ++i) {
      for (int t = 0; t < horizon; ++t) {
        if (!rng.Bernoulli(f.random_comm_loss_rate)) continue;
        const int len = f.random_comm_loss_min_steps +
                        static_cast<int>(rng.UniformInt(static_cast<uint32_t>(span)));
        loss_windows_.push_back({i, t, t + len});
        t += len;  // windows of one UAV do not overlap
      }
    }
  }
  if (f.random_failure_rate > 0) {
    for (int i = 0; i < uavs; ++i) {
      for (int t = 1; t < horizon; ++t) {
        if (rng.Bernoulli(f.random_failure_rate)) {
          auto& at = fail_at_step_[static_cast<size_t>(i)];
          at = at < 0 ? t : std::min(at, t);
          break;
        }
      }
    }
  }
  // Drawn last, so that the windows and failures above do not depend on it.
  std::fill(grounded_.begin(), grounded_.end(), uint8_t{0});
  if (fly_min > 0 && fly_min < uavs) {
    const int flying =
        fly_min + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(uavs - fly_min + 1)));
    for (int i = 0; i < uavs; ++i) order_[static_cast<size_t>(i)] = i;
    for (int i = 0; i < uavs - flying; ++i) {  // a partial Fisher-Yates shuffle
      const auto j = static_cast<size_t>(i) + rng.UniformInt(static_cast<uint32_t>(uavs - i));
      std::swap(order_[static_cast<size_t>(i)], order_[j]);
      grounded_[static_cast<size_t>(order_[static_cast<size_t>(i)])] = 1;
    }
  }
  for (int i = 0; i < uavs; ++i) {
    const auto u = static_cast<size_t>(i);
    flies_[u] = fail_at_step_[u] != 0 && fail_after_cells_[u] != 0 && grounded_[u] == 0;
  }
}

bool FaultSchedule::InLossWindow(int uav, int step) const {
  for (const Window& w : loss_windows_) {
    if (w.uav == uav && step >= w.start && step < w.end) return true;
  }
  return false;
}

}  // namespace sert::world
