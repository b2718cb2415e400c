// Episode end, mission time and the closing metrics (see episode_end.h; DESIGN.md §2).
#include "sert/world/episode_end.h"

#include <algorithm>

namespace sert::world {

namespace {
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

bool EpisodeEnd::Finish(const World& world, const GridMap& truth, const Coverage& coverage,
                        int step, const std::vector<uint8_t>& alive, const std::vector<Pos>& pos,
                        const SharedKnowledge& maps, EpisodeMetrics& m) {
  const bool success = coverage.complete();
  // No UAV left: every one failed (all_failed), or some returned to the UGV (all_left).
  const bool none_left = std::count(alive.begin(), alive.end(), uint8_t{1}) == 0;
  const bool truncated = !success && !none_left && step >= world.max_steps();
  if (!(success || none_left || truncated)) return false;
  m.success = success;
  m.all_failed = none_left && !success && m.uavs_retired == 0;
  m.all_left = none_left && !success && m.uavs_retired > 0;
  m.truncated = truncated;
  m.steps = step;
  const double dt = world.dt_s();
  m.coverage_time_s = step * dt;
  m.return_leg_s = 0;
  if (success && world.config().rules.finish_on_edge) {
    m.return_leg_s = ReturnLegSteps(truth, alive, pos, maps) * dt;
  }
  m.mission_time_s = m.coverage_time_s + m.return_leg_s;
  m.covered_cells = coverage.count();
  // In double: the float of the coverage curve would show 0.8 as 0.80000001.
  m.covered_fraction =
      coverage.to_cover() > 0 ? static_cast<double>(coverage.count()) / coverage.to_cover() : 1.0;
  m.overlap_area_m2 = m.overlap_cells * world.cell_area_m2();
  for (size_t u = 0; u < m.effective_coverage_m2.size(); ++u) {
    m.effective_coverage_m2[u] = (m.new_cells_per_uav[u] + 1) * world.cell_area_m2();
  }
  return true;
}

int EpisodeEnd::ReturnLegSteps(const GridMap& truth, const std::vector<uint8_t>& alive,
                               const std::vector<Pos>& pos, const SharedKnowledge& maps) {
  int worst = 0;
  for (size_t u = 0; u < alive.size(); ++u) {
    if (alive[u] == 0) continue;
    const uint8_t* known = maps.cdm(static_cast<int>(u));
    int found = -1;
    bfs_.Run(
        pos[u], [known](int /*from*/, int to) { return known[to] != kObstacle; },
        [&](int k) {
          if (!truth.IsEdge(truth.At(k))) return true;
          found = bfs_.dist_at(k);
          return false;
        });
    worst = std::max(worst, std::max(found, 0));
  }
  return worst;
}

}  // namespace sert::world
