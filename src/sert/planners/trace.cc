// The CSV trace of a rollout (see trace.h).
#include "sert/planners/trace.h"

#include <fmt/format.h>

#include <iterator>

namespace sert::planners {

namespace {

constexpr auto kObstacle = static_cast<uint8_t>(world::Cell::kObstacle);

// Appends `r:c` of cell index `k`, after a `;` unless it is the list's first.
void AppendCell(std::string& out, const world::Env& env, int k, bool& first) {
  const world::Pos p = env.truth().At(k);
  fmt::format_to(std::back_inserter(out), "{}{}:{}", first ? "" : ";", p.row, p.col);
  first = false;
}

}  // namespace

CsvTrace::CsvTrace()
    : text_(
          "episode,step,uav,row,col,action,blocked,reward,connected,covered,alive,returned,"
          "overlap,heard,pred_row,pred_col,predicted,reverted,known,layout\n") {}

void CsvTrace::BeginEpisode(const world::Env& env) {
  const auto cells = static_cast<size_t>(env.rows()) * static_cast<size_t>(env.cols());
  const auto n = static_cast<size_t>(env.num_uavs());
  pred_seen_.assign(n * cells, 0);
  known_seen_.assign(cells, 0);
  returned_at_.assign(n, std::string::npos);
}

void CsvTrace::OnStep(const world::Env& env) {
  const int step = env.step() - 1;
  const int cells = env.rows() * env.cols();
  if (step == 0) BeginEpisode(env);
  bool first_row = true;
  for (int i = 0; i < env.num_uavs(); ++i) {
    returned_at_[static_cast<size_t>(i)] = std::string::npos;
    const world::UavStep& s = env.last_step(i);
    if (!s.acted) continue;
    const world::Pos p = env.pos(i);
    const world::Pos pred = env.PredictedPos(i);
    auto out = std::back_inserter(text_);
    fmt::format_to(out, "{},{},{},{},{},{},{},{},{},{},{},", episode(), step, i, p.row, p.col,
                   world::MoveName(s.action), s.blocked ? 1 : 0, s.reward, env.connected(i) ? 1 : 0,
                   env.covered_count(), env.alive(i) ? 1 : 0);
    returned_at_[static_cast<size_t>(i)] = text_.size();
    fmt::format_to(out, "0,{},{},{},{},", s.overlap ? 1 : 0, env.UgvHears(i) ? 1 : 0,
                   pred.Valid() ? pred.row : -1, pred.Valid() ? pred.col : -1);
    // The prediction layer of UAV i: cells new to it, then cells gone from it uncovered.
    uint8_t* seen = &pred_seen_[static_cast<size_t>(i) * static_cast<size_t>(cells)];
    bool first = true;
    for (int k = 0; k < cells; ++k) {
      if (env.Predicted(i, k) && seen[k] == 0) AppendCell(text_, env, k, first);
    }
    text_ += ',';
    first = true;
    for (int k = 0; k < cells; ++k) {
      const bool now = env.Predicted(i, k);
      if (!now && seen[k] != 0 && !env.Covered(env.truth().At(k))) {
        AppendCell(text_, env, k, first);
      }
      seen[k] = now ? 1 : 0;
    }
    text_ += ',';
    if (first_row) {
      first = true;
      for (int k = 0; k < cells; ++k) {
        if (env.ugv_cdm()[k] == kObstacle && known_seen_[static_cast<size_t>(k)] == 0) {
          known_seen_[static_cast<size_t>(k)] = 1;
          AppendCell(text_, env, k, first);
        }
      }
    }
    text_ += ',';
    if (first_row && step == 0) {
      const world::World& w = env.world();
      fmt::format_to(out, "rows={} cols={} dt={} cell={} cover={} ugv={}:{} starts=", env.rows(),
                     env.cols(), w.dt_s(), w.cell_m(), env.metrics().cells_to_cover,
                     env.ugv_cell().row, env.ugv_cell().col);
      for (size_t u = 0; u < env.starts().size(); ++u) {
        fmt::format_to(out, "{}{}:{}", u == 0 ? "" : ";", env.starts()[u].row, env.starts()[u].col);
      }
      text_ += " obstacles=";
      first = true;
      for (int k = 0; k < cells; ++k) {
        if (env.truth().BlockedAt(k)) AppendCell(text_, env, k, first);
      }
    }
    text_ += '\n';
    first_row = false;
  }
}

void CsvTrace::OnReturn(const world::Env& /*env*/, int uav) {
  if (uav < 0 || static_cast<size_t>(uav) >= returned_at_.size()) return;
  const size_t at = returned_at_[static_cast<size_t>(uav)];
  if (at != std::string::npos) text_[at] = '1';
}

}  // namespace sert::planners
