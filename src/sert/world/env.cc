// The rules of the coverage world (DESIGN.md §2; paper §3.1-3.2): move resolution with the
// collision fixed point, coverage and sensing, the reward table, the CDM exchange through the
// UGV and peers, comm-loss windows, failures, endurance and the episode's metrics.
#include "sert/world/env.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "sert/core/error.h"
#include "sert/world/moves_and_collisions.h"

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);
}  // namespace

Env::Env(std::shared_ptr<const World> world)
    : world_(std::move(world)),
      n_(world_->num_uavs()),
      rows_(world_->rows()),
      cols_(world_->cols()),
      cells_(world_->cells()) {
  const auto n = static_cast<size_t>(n_);
  const auto cells = static_cast<size_t>(cells_);
  covered_.assign(cells, 0);
  to_cover_.assign(cells, 0);
  pos_.assign(n, kNoPos);
  pending_.assign(n, kNoPos);
  target_.assign(n, kNoPos);
  chose_.assign(n, 0);
  alive_.assign(n, 0);
  connected_.assign(n, 0);
  blocked_.assign(n, 0);
  group_.assign(n, 0);
  cdm_.assign(n * cells, 0);
  self_cdm_.assign(n * cells, 0);
  ugv_cdm_.assign(cells, 0);
  known_pos_.assign(n * n, kNoPos);
  ugv_pos_.assign(n, kNoPos);
  last_.assign(n, UavStep{});
  fail_at_step_.assign(n, -1);
  fail_after_cells_.assign(n, -1);
  bfs_.Resize(rows_, cols_);
  retired_.assign(n, 0);
  flies_.assign(n, 1);
  pred_.assign(n * cells, 0);
  pred_pos_.assign(n, kNoPos);
  from_pred_.assign(n * cells, 0);
  broadcast_cdm_.assign(cells, 0);
  merge_scratch_.assign(cells, 0);
  overlay_scratch_.assign(cells, 0);
}

// ---------------------------------------------------------------------------- reset

void Env::Reset(uint64_t seed) {
  const auto& cfg = world_->config();
  Rng layout_rng(DeriveSeed(seed, 1));
  Rng fault_rng(DeriveSeed(seed, 2));
  DrawFaults(fault_rng);  // first: the layout check knows who fails before moving
  DrawEpisodeLayout(layout_rng);
  ComputeCellsToCover();

  step_ = 0;
  done_ = false;
  std::fill(covered_.begin(), covered_.end(), 0);
  std::fill(cdm_.begin(), cdm_.end(), 0);
  std::fill(self_cdm_.begin(), self_cdm_.end(), 0);
  std::fill(ugv_cdm_.begin(), ugv_cdm_.end(), 0);
  std::fill(known_pos_.begin(), known_pos_.end(), kNoPos);
  std::fill(ugv_pos_.begin(), ugv_pos_.end(), kNoPos);
  std::fill(chose_.begin(), chose_.end(), 0);
  std::fill(pending_.begin(), pending_.end(), kNoPos);
  std::fill(retired_.begin(), retired_.end(), 0);
  if (prediction_used_) {
    prediction_used_ = false;
    std::fill(pred_.begin(), pred_.end(), 0);
    std::fill(pred_pos_.begin(), pred_pos_.end(), kNoPos);
    std::fill(from_pred_.begin(), from_pred_.end(), 0);
  }

  metrics_ = EpisodeMetrics{};
  const auto n = static_cast<size_t>(n_);
  metrics_.new_cells_per_uav.assign(n, 0);
  metrics_.overlap_per_uav.assign(n, 0);
  metrics_.effective_coverage_m2.assign(n, 0.0);
  metrics_.path_length_m.assign(n, 0.0);
  metrics_.steps_disconnected.assign(n, 0);
  metrics_.coverage_curve.clear();
  metrics_.coverage_curve.reserve(static_cast<size_t>(world_->max_steps()) + 1);
  metrics_.cells_to_cover = cells_to_cover_;
  metrics_.unreachable_cells = truth_.CountFree() - cells_to_cover_;

  covered_count_ = 0;
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    pos_[u] = starts_[u];
    alive_[u] = 1;
    last_[u] = UavStep{};
    uint8_t& c = covered_[static_cast<size_t>(truth_.Index(pos_[u]))];
    if (c == 0) {
      c = 1;
      ++covered_count_;
    }
    CoverAndSense(i);
  }
  (void)cfg;
  ExchangeAndFail();
  metrics_.coverage_curve.push_back(CoveredFraction());
  FinishEpisodeIfDone();
}

void Env::DrawEpisodeLayout(Rng& rng) {
  const auto& cfg = world_->config();
  // Fixed obstacles (redraw_obstacles = false) come from a stream that ignores the episode
  // seed, so every episode of every run sees the same layout.
  Rng fixed_rng(DeriveSeed(0x5e27'0b57ULL, 3));
  const bool random_layout = cfg.map.obstacles > 0 || world_->fixed_starts().empty();
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    flies_[u] = fail_at_step_[u] != 0 && fail_after_cells_[u] != 0;
  }
  // A trapped layout (start_layout.h, DESIGN.md §2 "Starts") is drawn again from the same
  // streams; the first draw, when it is not trapped, is the episode's as it always was.
  constexpr int kMaxDraws = 1000;
  for (int draw = 0; draw < kMaxDraws; ++draw) {
    DrawLayoutOnce(rng, fixed_rng);
    if (!random_layout || !StartsTrapped(truth_, starts_, flies_, layout_scratch_)) return;
  }
  ThrowInput(
      "no start layout out of {} draws of map.obstacles = {} random obstacles and {} starts "
      "lets the UAVs leave their starts without a collision (DESIGN.md §2, Starts)",
      kMaxDraws, cfg.map.obstacles, world_->fixed_starts().empty() ? "random" : "fixed");
}

void Env::DrawLayoutOnce(Rng& rng, Rng& fixed_obstacle_rng) {
  const auto& cfg = world_->config();
  truth_ = world_->base_map();
  const auto& fixed = world_->fixed_starts();
  Rng& obstacle_rng = cfg.map.redraw_obstacles ? rng : fixed_obstacle_rng;
  truth_.AddRandomObstacles(cfg.map.obstacles, fixed, obstacle_rng);
  starts_.assign(fixed.begin(), fixed.end());
  if (starts_.empty()) {
    // Random distinct free cells (paper §5.1: "randomly positioned within the grid").
    free_scratch_.clear();
    for (int k = 0; k < cells_; ++k) {
      if (!truth_.BlockedAt(k)) free_scratch_.push_back(k);
    }
    for (int i = 0; i < n_; ++i) {
      const auto left = static_cast<uint32_t>(free_scratch_.size() - static_cast<size_t>(i));
      const size_t j = static_cast<size_t>(i) + rng.UniformInt(left);
      std::swap(free_scratch_[static_cast<size_t>(i)], free_scratch_[j]);
      starts_.push_back(truth_.At(free_scratch_[static_cast<size_t>(i)]));
    }
  }
}

void Env::DrawFaults(Rng& rng) {
  const auto& f = world_->config().faults;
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
  const int horizon = world_->max_steps();
  if (f.random_comm_loss_rate > 0) {
    const int span = f.random_comm_loss_max_steps - f.random_comm_loss_min_steps + 1;
    for (int i = 0; i < n_; ++i) {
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
    for (int i = 0; i < n_; ++i) {
      for (int t = 1; t < horizon; ++t) {
        if (rng.Bernoulli(f.random_failure_rate)) {
          auto& at = fail_at_step_[static_cast<size_t>(i)];
          at = at < 0 ? t : std::min(at, t);
          break;
        }
      }
    }
  }
}

void Env::ComputeCellsToCover() {
  bfs_.Run(starts_, FreeCells(truth_));
  for (int k = 0; k < cells_; ++k)
    to_cover_[static_cast<size_t>(k)] = bfs_.dist_at(k) != kUnreached;
  cells_to_cover_ = bfs_.num_reached();
}

// ---------------------------------------------------------------------------- decisions

int Env::num_alive() const {
  return static_cast<int>(std::count(alive_.begin(), alive_.end(), uint8_t{1}));
}

bool Env::Hears(int i, int j) const {
  if (i == j) return true;
  return group_[static_cast<size_t>(i)] >= 0 &&
         group_[static_cast<size_t>(i)] == group_[static_cast<size_t>(j)];
}

uint8_t Env::LegalMask(int uav) const {
  return LegalMoves(rows_, cols_, pos_[static_cast<size_t>(uav)], cdm(uav),
                    world_->config().rules.mask_known_obstacles);
}

void Env::Choose(int uav, Move move) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  const auto u = static_cast<size_t>(uav);
  if (done_) ThrowInput("step {}: the episode has ended; UAV {} cannot move", step_, uav);
  if (alive_[u] == 0) ThrowInput("step {}: UAV {} has failed and cannot move", step_, uav);
  if (chose_[u] != 0) ThrowInput("step {}: UAV {} already chose its move", step_, uav);
  if ((LegalMask(uav) & (1u << static_cast<int>(move))) == 0) {
    const Pos p = pos_[u];
    ThrowInput("step {}: UAV {} at [{}, {}] cannot move {} (masked: {})", step_, uav, p.row, p.col,
               MoveName(move),
               truth_.InBounds(Apply(p, move)) ? "known obstacle" : "leaves the grid");
  }
  chose_[u] = 1;
  pending_[u] = Apply(pos_[u], move);
  last_[u].action = move;
}

// ---------------------------------------------------------------------------- resolution

float Env::Step(std::span<const Move> joint) {
  SERT_CHECK(static_cast<int>(joint.size()) == n_);
  for (int i = 0; i < n_; ++i) {
    if (alive_[static_cast<size_t>(i)] != 0) Choose(i, joint[static_cast<size_t>(i)]);
  }
  return Step();
}

float Env::Step() {
  if (done_) ThrowInput("step {}: the episode has ended", step_);
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive_[u] != 0 && chose_[u] == 0) ThrowInput("step {}: UAV {} has no move", step_, i);
  }
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive_[u] != 0 && connected_[u] == 0) ++metrics_.steps_disconnected[u];
  }

  ResolveMoves();
  const double cell_m = world_->cell_m();
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    UavStep& s = last_[u];
    const Move action = s.action;
    s = UavStep{};
    s.action = action;
    if (alive_[u] == 0) continue;
    s.acted = true;
    if (blocked_[u] != 0) {
      s.blocked = true;
      if (truth_.Blocked(target_[u])) {
        ++metrics_.collisions_obstacle;
        // The UAV learns the obstacle it flew into, as sensing would (DESIGN.md §2).
        const size_t k =
            u * static_cast<size_t>(cells_) + static_cast<size_t>(truth_.Index(target_[u]));
        cdm_[k] = kObstacle;
        self_cdm_[k] = kObstacle;
        if (prediction_used_) from_pred_[k] = 0;
      } else {
        ++metrics_.collisions_uav;
      }
    } else {
      pos_[u] = target_[u];
      metrics_.path_length_m[u] += cell_m;
      uint8_t& c = covered_[static_cast<size_t>(truth_.Index(pos_[u]))];
      if (c == 0) {
        c = 1;
        ++covered_count_;
        s.new_cell = true;
        ++metrics_.new_cells_per_uav[u];
      } else {
        s.overlap = true;
        ++metrics_.overlap_cells;
        ++metrics_.overlap_per_uav[u];
      }
    }
    CoverAndSense(i);
  }

  ++step_;
  std::fill(chose_.begin(), chose_.end(), 0);
  std::fill(pending_.begin(), pending_.end(), kNoPos);
  ExchangeAndFail();
  FinishEpisodeIfDone();
  AssignRewards();
  metrics_.steps = step_;
  metrics_.coverage_curve.push_back(CoveredFraction());
  float joint = 0;
  for (const UavStep& s : last_) joint += s.reward;
  metrics_.joint_return += step_return_;  // in double, from the table's values
  return joint;
}

void Env::ResolveMoves() {
  // Targets of alive UAVs; failed UAVs are out of the airspace.
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    blocked_[u] = 0;
    if (alive_[u] == 0) continue;
    target_[u] = pending_[u];
    if (truth_.Blocked(target_[u])) blocked_[u] = 1;
  }
  // Same target or swap: both blocked.
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive_[u] == 0) continue;
    for (int j = i + 1; j < n_; ++j) {
      const auto v = static_cast<size_t>(j);
      if (alive_[v] == 0) continue;
      const bool same = target_[u] == target_[v];
      const bool swap = target_[u] == pos_[v] && target_[v] == pos_[u];
      if (same || swap) blocked_[u] = blocked_[v] = 1;
    }
  }
  // A move onto the cell of a UAV that stays (blocked) is blocked too, to a fixed point.
  bool changed = true;
  while (changed) {
    changed = false;
    for (int i = 0; i < n_; ++i) {
      const auto u = static_cast<size_t>(i);
      if (alive_[u] == 0 || blocked_[u] != 0) continue;
      for (int j = 0; j < n_; ++j) {
        const auto v = static_cast<size_t>(j);
        if (j == i || alive_[v] == 0 || blocked_[v] == 0) continue;
        if (target_[u] == pos_[v]) {
          blocked_[u] = 1;
          changed = true;
          break;
        }
      }
    }
  }
}

void Env::CoverAndSense(int uav) {
  const auto u = static_cast<size_t>(uav);
  uint8_t* mine = &cdm_[u * static_cast<size_t>(cells_)];
  uint8_t* self = &self_cdm_[u * static_cast<size_t>(cells_)];
  const Pos p = pos_[u];
  const int here = truth_.Index(p);
  mine[here] = std::max(mine[here], kCovered);
  self[here] = std::max(self[here], kCovered);
  uint8_t* flags = prediction_used_ ? &from_pred_[u * static_cast<size_t>(cells_)] : nullptr;
  if (flags != nullptr) flags[here] = 0;  // seen for real
  const int r = world_->config().fleet.sense_radius;
  const int r0 = std::max(0, p.row - r);
  const int r1 = std::min(rows_ - 1, p.row + r);
  const int c0 = std::max(0, p.col - r);
  const int c1 = std::min(cols_ - 1, p.col + r);
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      const int k = row * cols_ + col;
      if (truth_.BlockedAt(k)) {
        mine[k] = kObstacle;
        self[k] = kObstacle;
        if (flags != nullptr) flags[k] = 0;
      }
    }
  }
}

bool Env::InLossWindow(int uav, int step) const {
  for (const Window& w : loss_windows_) {
    if (w.uav == uav && step >= w.start && step < w.end) return true;
  }
  return false;
}

void Env::UpdateLinks() {
  const auto& comms = world_->config().comms;
  ugv_cell_ = world_->UgvCellAt(step_);
  const double cell_m = world_->cell_m();
  auto dist_m = [cell_m](Pos a, Pos b) {
    const double dr = a.row - b.row;
    const double dc = a.col - b.col;
    return std::sqrt(dr * dr + dc * dc) * cell_m;
  };
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    bool link = alive_[u] != 0 && !InLossWindow(i, step_);
    if (link && comms.ugv_range_m > 0) link = dist_m(pos_[u], ugv_cell_) <= comms.ugv_range_m;
    connected_[u] = link;
  }
  // Groups that exchange data this step: the UGV with every connected UAV (group 0), and
  // UAVs within peer range of each other, transitively (a union-find over N <= 8 nodes).
  int parent[kMaxUavs + 1];
  const int ugv = n_;
  for (int k = 0; k <= n_; ++k) parent[k] = k;
  auto find = [&parent](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](int a, int b) { parent[find(a)] = find(b); };
  for (int i = 0; i < n_; ++i) {
    if (connected_[static_cast<size_t>(i)] != 0) unite(i, ugv);
  }
  if (comms.peer_range_m > 0) {
    // A comm-loss window silences the UAV's radio: no peer links either.
    for (int i = 0; i < n_; ++i) {
      if (alive_[static_cast<size_t>(i)] == 0 || InLossWindow(i, step_)) continue;
      for (int j = i + 1; j < n_; ++j) {
        if (alive_[static_cast<size_t>(j)] == 0 || InLossWindow(j, step_)) continue;
        if (dist_m(pos_[static_cast<size_t>(i)], pos_[static_cast<size_t>(j)]) <=
            comms.peer_range_m) {
          unite(i, j);
        }
      }
    }
  }
  for (int i = 0; i < n_; ++i) {
    group_[static_cast<size_t>(i)] = alive_[static_cast<size_t>(i)] != 0 ? find(i) : -1;
  }
  ugv_group_ = find(ugv);
}

void Env::Exchange() {
  const auto cells = static_cast<size_t>(cells_);
  if (prediction_used_) {
    // A UAV the UGV hears again (or that left) replaces its prediction with the truth.
    for (int j = 0; j < n_; ++j) {
      const auto v = static_cast<size_t>(j);
      if (alive_[v] != 0 && group_[v] != ugv_group_) continue;
      std::fill(&pred_[v * cells], &pred_[v * cells] + cells, 0);
      pred_pos_[v] = kNoPos;
    }
  }
  // Everyone knows its own position.
  for (int i = 0; i < n_; ++i) {
    known_pos_[static_cast<size_t>(i * n_ + i)] =
        alive_[static_cast<size_t>(i)] ? pos_[static_cast<size_t>(i)] : kNoPos;
  }
  for (int g = 0; g <= n_; ++g) {
    // Members of group g (a group is named by its union-find root).
    int members[kMaxUavs];
    int count = 0;
    for (int i = 0; i < n_; ++i) {
      if (group_[static_cast<size_t>(i)] == g) members[count++] = i;
    }
    const bool with_ugv = ugv_group_ == g;
    if (count == 0 || (count == 1 && !with_ugv)) continue;
    if (prediction_used_) {
      MergeGroupWithPredictions(members, count, with_ugv);
    } else {
      // Merge CDMs by element-wise max (paper §3.1.1) into the first member, then copy back.
      uint8_t* merged = with_ugv ? ugv_cdm_.data() : &cdm_[static_cast<size_t>(members[0]) * cells];
      for (int k = 0; k < count; ++k) {
        const uint8_t* src = &cdm_[static_cast<size_t>(members[k]) * cells];
        if (src == merged) continue;
        for (size_t c = 0; c < cells; ++c) merged[c] = std::max(merged[c], src[c]);
      }
      for (int k = 0; k < count; ++k) {
        uint8_t* dst = &cdm_[static_cast<size_t>(members[k]) * cells];
        if (dst != merged) std::copy(merged, merged + cells, dst);
      }
    }
    // Positions: members learn each other's; with the UGV, also its last-known positions.
    if (with_ugv) {
      for (int k = 0; k < count; ++k)
        ugv_pos_[static_cast<size_t>(members[k])] = pos_[static_cast<size_t>(members[k])];
    }
    for (int a = 0; a < count; ++a) {
      const int i = members[a];
      for (int j = 0; j < n_; ++j) {
        Pos& known = known_pos_[static_cast<size_t>(i * n_ + j)];
        if (group_[static_cast<size_t>(j)] == g) {
          known = pos_[static_cast<size_t>(j)];
        } else if (with_ugv && UgvBelievedPos(j).Valid()) {
          known = UgvBelievedPos(j);
        }
      }
    }
  }
  // A failed UAV disappears from every view.
  for (int j = 0; j < n_; ++j) {
    if (alive_[static_cast<size_t>(j)] != 0) continue;
    ugv_pos_[static_cast<size_t>(j)] = kNoPos;
    for (int i = 0; i < n_; ++i) known_pos_[static_cast<size_t>(i * n_ + j)] = kNoPos;
  }
  if (prediction_used_) {
    std::copy(ugv_cdm_.begin(), ugv_cdm_.end(), broadcast_cdm_.begin());
    for (int j = 0; j < n_; ++j) {
      const uint8_t* layer = &pred_[static_cast<size_t>(j) * cells];
      for (size_t c = 0; c < cells; ++c) {
        if (layer[c] != 0 && broadcast_cdm_[c] == 0) broadcast_cdm_[c] = kCovered;
      }
    }
  }
}

void Env::MergeGroupWithPredictions(const int* members, int count, bool with_ugv) {
  const auto cells = static_cast<size_t>(cells_);
  uint8_t* merged = merge_scratch_.data();
  uint8_t* overlay = overlay_scratch_.data();
  // True knowledge only: a cell a member holds from a prediction does not travel upward.
  if (with_ugv) {
    std::copy(ugv_cdm_.begin(), ugv_cdm_.end(), merged);
  } else {
    std::fill(merged, merged + cells, 0);
  }
  std::fill(overlay, overlay + cells, 0);
  for (int k = 0; k < count; ++k) {
    const size_t base = static_cast<size_t>(members[k]) * cells;
    const uint8_t* src = &cdm_[base];
    const uint8_t* flags = &from_pred_[base];
    for (size_t c = 0; c < cells; ++c) {
      if (flags[c] != 0) {
        overlay[c] = 1;  // peers pass on the prediction they last heard
      } else {
        merged[c] = std::max(merged[c], src[c]);
      }
    }
  }
  if (with_ugv) {
    std::copy(merged, merged + cells, ugv_cdm_.begin());
    // The UGV's current predictions replace whatever its members heard before.
    std::fill(overlay, overlay + cells, 0);
    for (int j = 0; j < n_; ++j) {
      const uint8_t* layer = &pred_[static_cast<size_t>(j) * cells];
      for (size_t c = 0; c < cells; ++c) overlay[c] |= layer[c];
    }
  }
  for (int k = 0; k < count; ++k) {
    const size_t base = static_cast<size_t>(members[k]) * cells;
    uint8_t* dst = &cdm_[base];
    uint8_t* flags = &from_pred_[base];
    for (size_t c = 0; c < cells; ++c) {
      const bool predicted = overlay[c] != 0 && merged[c] == 0;
      dst[c] = predicted ? kCovered : merged[c];
      flags[c] = predicted ? 1 : 0;
    }
  }
}

void Env::Predict(int uav, Pos p) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  const auto u = static_cast<size_t>(uav);
  if (alive_[u] == 0)
    ThrowInput("step {}: UAV {} has left the mission; nothing to predict", step_, uav);
  if (group_[u] == ugv_group_) {
    ThrowInput("step {}: the UGV hears UAV {}; it predicts only UAVs it cannot hear", step_, uav);
  }
  if (!truth_.InBounds(p)) ThrowInput("predicted cell [{}, {}] is off the grid", p.row, p.col);
  if (!prediction_used_) {
    prediction_used_ = true;
    std::copy(ugv_cdm_.begin(), ugv_cdm_.end(), broadcast_cdm_.begin());
  }
  pred_[u * static_cast<size_t>(cells_) + static_cast<size_t>(truth_.Index(p))] = 1;
  pred_pos_[u] = p;
}

void Env::ClearPrediction(int uav) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  const auto u = static_cast<size_t>(uav);
  if (prediction_used_) std::fill_n(&pred_[u * static_cast<size_t>(cells_)], cells_, 0);
  pred_pos_[u] = kNoPos;
}

bool Env::AtUgv(Pos p) const {
  if (p == ugv_cell_) return true;
  // Where the UGV stands on an obstacle cell a UAV docks from a neighbouring cell.
  const int d = std::abs(p.row - ugv_cell_.row) + std::abs(p.col - ugv_cell_.col);
  return d == 1 && truth_.Blocked(ugv_cell_);
}

void Env::Retire(int uav) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  const auto u = static_cast<size_t>(uav);
  if (alive_[u] == 0) ThrowInput("step {}: UAV {} has already left the mission", step_, uav);
  if (!AtUgv(pos_[u])) {
    ThrowInput("step {}: UAV {} at [{}, {}] is not on the UGV's cell [{}, {}]", step_, uav,
               pos_[u].row, pos_[u].col, ugv_cell_.row, ugv_cell_.col);
  }
  // Docked: the UGV reads everything the UAV saw itself.
  const auto cells = static_cast<size_t>(cells_);
  const uint8_t* own = &cdm_[u * cells];
  const uint8_t* flags = prediction_used_ ? &from_pred_[u * cells] : nullptr;
  for (size_t c = 0; c < cells; ++c) {
    if (flags == nullptr || flags[c] == 0) ugv_cdm_[c] = std::max(ugv_cdm_[c], own[c]);
  }
  alive_[u] = 0;
  connected_[u] = 0;
  retired_[u] = 1;
  ++metrics_.uavs_retired;
  group_[u] = -1;
  ugv_pos_[u] = kNoPos;
  pred_pos_[u] = kNoPos;
  for (int i = 0; i < n_; ++i) known_pos_[static_cast<size_t>(i * n_ + uav)] = kNoPos;
  if (!done_) FinishEpisodeIfDone();
}

void Env::ExchangeAndFail() {
  // A UAV that fails after this step still flew it: what it saw reaches the others first
  // (its cells stay covered in every merged CDM), then it leaves every view.
  UpdateLinks();
  Exchange();
  if (ApplyFailures()) {
    UpdateLinks();
    Exchange();
  }
}

bool Env::ApplyFailures() {
  bool any = false;
  // Both conditions hold from the start on: `at_step = 0` and `after_cells = 0` fail the UAV
  // before its first move.
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive_[u] == 0) continue;
    const int after = fail_after_cells_[u];
    const int at = fail_at_step_[u];
    if ((after >= 0 && metrics_.new_cells_per_uav[u] >= after) || (at >= 0 && step_ >= at)) {
      Fail(i);
      any = true;
    }
  }
  return any;
}

void Env::Fail(int uav) {
  const auto u = static_cast<size_t>(uav);
  alive_[u] = 0;
  connected_[u] = 0;
  ++metrics_.uavs_failed;
}

float Env::CoveredFraction() const {
  return cells_to_cover_ > 0
             ? static_cast<float>(covered_count_) / static_cast<float>(cells_to_cover_)
             : 1.0f;
}

void Env::FinishEpisodeIfDone() {
  const bool success = covered_count_ >= cells_to_cover_;
  // No UAV left: every one failed (all_failed), or some returned to the UGV (all_left).
  const bool none_left = num_alive() == 0;
  const bool truncated = !success && !none_left && step_ >= world_->max_steps();
  if (!(success || none_left || truncated)) return;
  done_ = true;
  metrics_.success = success;
  metrics_.all_failed = none_left && !success && metrics_.uavs_retired == 0;
  metrics_.all_left = none_left && !success && metrics_.uavs_retired > 0;
  metrics_.truncated = truncated;
  metrics_.steps = step_;
  const double dt = world_->dt_s();
  metrics_.coverage_time_s = step_ * dt;
  metrics_.return_leg_s = 0;
  if (success && world_->config().rules.finish_on_edge)
    metrics_.return_leg_s = ReturnLegSteps() * dt;
  metrics_.mission_time_s = metrics_.coverage_time_s + metrics_.return_leg_s;
  metrics_.covered_cells = covered_count_;
  // In double: the float of the coverage curve would show 0.8 as 0.80000001.
  metrics_.covered_fraction =
      cells_to_cover_ > 0 ? static_cast<double>(covered_count_) / cells_to_cover_ : 1.0;
  metrics_.overlap_area_m2 = metrics_.overlap_cells * world_->cell_area_m2();
  // Effective coverage (paper §3.1.3) = cells UAV i covered - its overlaps = the cells it
  // covered first, its start cell included, so the fleet's sum is the covered area.
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    metrics_.effective_coverage_m2[u] =
        (metrics_.new_cells_per_uav[u] + 1) * world_->cell_area_m2();
  }
}

void Env::AssignRewards() {
  const RewardConfig& r = world_->rewards();
  const bool last = done_;  // this step is k = K_f
  step_return_ = 0;
  for (UavStep& s : last_) {
    if (!s.acted) continue;
    double v = r.step;
    if (s.blocked) {
      v = (last ? r.collision_last : r.collision) + r.step;
    } else if (s.new_cell) {
      v += last ? r.new_cell_last : r.new_cell;
    } else if (s.overlap) {
      v += last ? r.overlap_last : r.overlap;
    }
    s.reward = static_cast<float>(v);
    step_return_ += v;
  }
}

int Env::ReturnLegSteps() const {
  // Each alive UAV flies the shortest path it knows (avoiding known obstacles) to the
  // nearest edge cell; the leg lasts as long as the longest of them.
  int worst = 0;
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (alive_[u] == 0) continue;
    const uint8_t* known = cdm(i);
    int found = -1;
    bfs_.Run(
        pos_[u], [known](int /*from*/, int to) { return known[to] != kObstacle; },
        [&](int k) {
          if (!truth_.IsEdge(truth_.At(k))) return true;
          found = bfs_.dist_at(k);
          return false;
        });
    worst = std::max(worst, std::max(found, 0));
  }
  return worst;
}

}  // namespace sert::world
