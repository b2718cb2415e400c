// Episode paths for the path pictures (see path_record.h).
#include "sert/experiments/path_record.h"

namespace sert::experiments {

void PathRecorder::Begin(const world::Env& env) {
  begun_ = true;
  rows_ = env.rows();
  cols_ = env.cols();
  cell_m_ = env.world().cell_m();
  dt_s_ = env.world().dt_s();
  obstacles_.clear();
  const world::GridMap& truth = env.truth();
  for (int k = 0; k < truth.size(); ++k) {
    if (truth.BlockedAt(k)) {
      const world::Pos p = truth.At(k);
      obstacles_.push_back({p.row, p.col});
    }
  }
  ugv_ = {env.ugv_cell().row, env.ugv_cell().col};
  tracks_.assign(static_cast<size_t>(env.num_uavs()), Track{});
  for (int i = 0; i < env.num_uavs(); ++i) {
    const world::Pos s = env.starts()[static_cast<size_t>(i)];
    Track& t = tracks_[static_cast<size_t>(i)];
    t.cells.push_back({s.row, s.col});
    // The link of step 0 (when Begin runs after step 0, the env already shows step 1's).
    t.connected.push_back(env.InLossWindow(i, 0) ? 0 : 1);
  }
}

void PathRecorder::OnStep(const world::Env& env) {
  if (!begun_) {
    // The first call comes after step 0: the starts and layout are still those of Reset.
    Begin(env);
  }
  const int step = env.step() - 1;
  for (int i = 0; i < env.num_uavs(); ++i) {
    Track& t = tracks_[static_cast<size_t>(i)];
    if (t.failed_step >= 0) continue;
    const world::Pos p = env.pos(i);
    // A UAV that fails at the end of a step made that step's move first.
    if (env.last_step(i).acted) {
      t.cells.push_back({p.row, p.col});
      t.connected.push_back(env.connected(i) ? 1 : 0);
    }
    if (!env.alive(i)) t.failed_step = step;
  }
}

nlohmann::json PathRecorder::ToJson() const {
  nlohmann::json j;
  j["rows"] = rows_;
  j["cols"] = cols_;
  j["cell_m"] = cell_m_;
  j["dt_s"] = dt_s_;
  j["obstacles"] = obstacles_;
  j["ugv"] = ugv_;
  nlohmann::json uavs = nlohmann::json::array();
  for (const Track& t : tracks_) {
    nlohmann::json u;
    u["start"] = t.cells.front();
    u["cells"] = t.cells;
    u["connected"] = t.connected;
    u["failed_step"] = t.failed_step;
    uavs.push_back(std::move(u));
  }
  j["uavs"] = std::move(uavs);
  nlohmann::json m = nlohmann::json::object();
  for (const auto& [name, v] : world::ScalarMetrics(metrics_)) m[name] = v;
  j["metrics"] = std::move(m);
  return j;
}

}  // namespace sert::experiments
