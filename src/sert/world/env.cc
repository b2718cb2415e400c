// The coverage environment's checked entry points (DESIGN.md §2; paper §3.1-3.2): Reset,
// Choose, Step, Predict, Retire, which check their inputs, run the rules of the parts in
// env.h's order and record the episode's metrics.
#include "sert/world/env.h"

#include <algorithm>
#include <cstdlib>

#include "sert/core/error.h"

namespace sert::world {

Env::Env(std::shared_ptr<const World> world) : world_(std::move(world)), n_(world_->num_uavs()) {
  const auto n = static_cast<size_t>(n_);
  fleet_.pos.assign(n, kNoPos);
  fleet_.alive.assign(n, 0);
  fleet_.retired.assign(n, 0);
  fleet_.last.assign(n, UavStep{});
  fleet_.idle.assign(n, 0);
  coverage_.Resize(world_->rows(), world_->cols());
  moves_.Resize(n_);
  links_.Resize(n_);
  maps_.Resize(n_, world_->cells());
  prediction_.Resize(n_, world_->cells());
  faults_.Resize(n_);
  end_.Resize(world_->rows(), world_->cols());
}

// ---------------------------------------------------------------------------- reset

void Env::Reset(uint64_t seed) {
  Rng layout_rng(DeriveSeed(seed, 1));
  Rng fault_rng(DeriveSeed(seed, 2));
  // Faults first: the layout check knows who fails before moving.
  faults_.Draw(world_->config().faults, n_, world_->max_steps(), fault_rng,
               world_->config().fleet.fly_min);
  layout_.Draw(*world_, layout_rng, faults_.flies());
  coverage_.Begin(truth(), layout_.starts());

  step_ = 0;
  done_ = false;
  maps_.Reset();
  moves_.Clear();
  std::fill(fleet_.retired.begin(), fleet_.retired.end(), 0);
  std::fill(fleet_.idle.begin(), fleet_.idle.end(), 0);
  prediction_.Reset();

  metrics_ = EpisodeMetrics{};
  const auto n = static_cast<size_t>(n_);
  metrics_.new_cells_per_uav.assign(n, 0);
  metrics_.overlap_per_uav.assign(n, 0);
  metrics_.effective_coverage_m2.assign(n, 0.0);
  metrics_.path_length_m.assign(n, 0.0);
  metrics_.steps_disconnected.assign(n, 0);
  metrics_.coverage_curve.clear();
  metrics_.coverage_curve.reserve(static_cast<size_t>(world_->max_steps()) + 1);
  metrics_.cells_to_cover = coverage_.to_cover();
  metrics_.unreachable_cells = truth().CountFree() - coverage_.to_cover();

  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    fleet_.pos[u] = layout_.starts()[u];
    fleet_.last[u] = UavStep{};
    // A grounded UAV (fleet.fly_min) is out of the mission from the start: it covers and
    // senses nothing and is no failure.
    fleet_.alive[u] = faults_.Grounded(i) ? 0 : 1;
    if (!alive(i)) continue;
    coverage_.Cover(truth().Index(fleet_.pos[u]));
    Sense(i);
  }
  ExchangeAndFail();
  metrics_.coverage_curve.push_back(coverage_.Fraction());
  FinishEpisodeIfDone();
}

void Env::PreCover(std::span<const int> cells) {
  if (step_ != 0 || done_) {
    ThrowInput("step {}: cells can be pre-covered only before the first move", step_);
  }
  for (int i = 0; i < n_; ++i) {
    if (moves_.chose(i)) ThrowInput("UAV {} already chose its move: too late to pre-cover", i);
  }
  const int radius = world_->config().fleet.sense_radius;
  for (const int c : cells) {
    if (c < 0 || c >= world_->cells()) {
      ThrowInput("cell {} to pre-cover is off the {} x {} grid", c, rows(), cols());
    }
    if (!coverage_.needs_cover(c)) {
      const Pos p = truth().At(c);
      ThrowInput("cell [{}, {}] to pre-cover does not need coverage (an obstacle or unreachable)",
                 p.row, p.col);
    }
    coverage_.Cover(c);
    maps_.KnowCovered(truth(), radius, truth().At(c), fleet_.alive);
  }
  metrics_.coverage_curve.back() = coverage_.Fraction();
  FinishEpisodeIfDone();
}

// ---------------------------------------------------------------------------- decisions

int Env::num_alive() const {
  return static_cast<int>(std::count(fleet_.alive.begin(), fleet_.alive.end(), uint8_t{1}));
}

uint8_t Env::LegalMask(int uav) const {
  return LegalMoves(rows(), cols(), pos(uav), cdm(uav),
                    world_->config().rules.mask_known_obstacles);
}

void Env::CheckCanChoose(int uav) const {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  if (done_) ThrowInput("step {}: the episode has ended; UAV {} cannot move", step_, uav);
  if (!alive(uav)) ThrowInput("step {}: UAV {} has failed and cannot move", step_, uav);
  if (moves_.chose(uav)) ThrowInput("step {}: UAV {} already chose its move", step_, uav);
}

void Env::Choose(int uav, Move move) {
  CheckCanChoose(uav);
  const Pos p = pos(uav);
  if ((LegalMask(uav) & (1u << static_cast<int>(move))) == 0) {
    ThrowInput("step {}: UAV {} at [{}, {}] cannot move {} (masked: {})", step_, uav, p.row, p.col,
               MoveName(move),
               truth().InBounds(Apply(p, move)) ? "known obstacle" : "leaves the grid");
  }
  moves_.Choose(uav, Apply(p, move));
  fleet_.last[static_cast<size_t>(uav)].action = move;
}

void Env::ChooseUnmasked(int uav, Move move) {
  CheckCanChoose(uav);
  const Pos p = pos(uav);
  const Pos target = Apply(p, move);
  if (truth().InBounds(target)) {
    moves_.Choose(uav, target);
  } else {
    moves_.ChooseOffGrid(uav, p);
  }
  fleet_.last[static_cast<size_t>(uav)].action = move;
}

// ---------------------------------------------------------------------------- resolution

float Env::Step(std::span<const Move> joint) {
  SERT_CHECK(static_cast<int>(joint.size()) == n_);
  for (int i = 0; i < n_; ++i) {
    if (alive(i)) Choose(i, joint[static_cast<size_t>(i)]);
  }
  return Step();
}

float Env::Step() {
  if (done_) ThrowInput("step {}: the episode has ended", step_);
  for (int i = 0; i < n_; ++i) {
    if (alive(i) && !moves_.chose(i)) ThrowInput("step {}: UAV {} has no move", step_, i);
  }
  for (int i = 0; i < n_; ++i) {
    if (alive(i) && !connected(i)) ++metrics_.steps_disconnected[static_cast<size_t>(i)];
  }

  moves_.Resolve(truth(), fleet_.alive, fleet_.pos);
  const double cell_m = world_->cell_m();
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    UavStep& s = fleet_.last[u];
    const Move action = s.action;
    s = UavStep{};
    s.action = action;
    if (!alive(i)) continue;
    s.acted = true;
    if (moves_.blocked(i)) {
      s.blocked = true;
      ++fleet_.idle[u];
      if (moves_.off_grid(i)) {
        ++metrics_.collisions_obstacle;  // the grid's edge, a wall with nothing to sense
      } else if (truth().Blocked(moves_.target(i))) {
        ++metrics_.collisions_obstacle;
        // The UAV learns the obstacle it flew into, as sensing would (DESIGN.md §2).
        maps_.SenseObstacle(i, truth().Index(moves_.target(i)), prediction_.flags(i));
      } else {
        ++metrics_.collisions_uav;
      }
    } else {
      fleet_.pos[u] = moves_.target(i);
      metrics_.path_length_m[u] += cell_m;
      // Its CDM before this step's sensing: did the UAV enter a cell it knew covered?
      const bool known_covered =
          (cdm(i)[truth().Index(fleet_.pos[u])] & static_cast<uint8_t>(Cell::kCovered)) != 0;
      fleet_.idle[u] = known_covered ? fleet_.idle[u] + 1 : 0;
      if (coverage_.Cover(truth().Index(fleet_.pos[u]))) {
        s.new_cell = true;
        ++metrics_.new_cells_per_uav[u];
      } else {
        s.overlap = true;
        ++metrics_.overlap_cells;
        ++metrics_.overlap_per_uav[u];
      }
    }
    Sense(i);
  }

  ++step_;
  moves_.Clear();
  ExchangeAndFail();
  FinishEpisodeIfDone();
  const double step_return = AssignRewards(world_->rewards(), done_, fleet_.last);
  metrics_.steps = step_;
  metrics_.coverage_curve.push_back(coverage_.Fraction());
  float joint = 0;
  for (const UavStep& s : fleet_.last) joint += s.reward;
  metrics_.joint_return += step_return;  // in double, from the table's values
  return joint;
}

void Env::Sense(int uav) {
  maps_.Sense(truth(), world_->config().fleet.sense_radius, uav, pos(uav), prediction_.flags(uav));
}

void Env::ExchangeAndFail() {
  // A UAV that fails after this step still flew it: what it saw reaches the others first
  // (its cells stay covered in every merged CDM), then it leaves every view.
  links_.Update(*world_, step_, fleet_.alive, fleet_.pos, faults_);
  maps_.Exchange(links_, fleet_.alive, fleet_.pos, prediction_);
  if (ApplyFailures()) {
    links_.Update(*world_, step_, fleet_.alive, fleet_.pos, faults_);
    maps_.Exchange(links_, fleet_.alive, fleet_.pos, prediction_);
  }
}

bool Env::ApplyFailures() {
  bool any = false;
  for (int i = 0; i < n_; ++i) {
    const auto u = static_cast<size_t>(i);
    if (!alive(i) || !faults_.FailsNow(i, step_, metrics_.new_cells_per_uav[u])) continue;
    fleet_.alive[u] = 0;
    links_.Disconnect(i);
    ++metrics_.uavs_failed;
    any = true;
  }
  return any;
}

void Env::FinishEpisodeIfDone() {
  if (end_.Finish(*world_, truth(), coverage_, step_, fleet_.alive, fleet_.pos, maps_, metrics_)) {
    done_ = true;
  }
}

// ---------------------------------------------------------------------------- the UGV's calls

void Env::Predict(int uav, Pos p) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  if (!alive(uav))
    ThrowInput("step {}: UAV {} has left the mission; nothing to predict", step_, uav);
  if (links_.group(uav) == links_.ugv_group()) {
    ThrowInput("step {}: the UGV hears UAV {}; it predicts only UAVs it cannot hear", step_, uav);
  }
  if (!truth().InBounds(p)) ThrowInput("predicted cell [{}, {}] is off the grid", p.row, p.col);
  prediction_.Predict(uav, truth().Index(p), p, maps_.ugv_cdm());
}

void Env::ClearPrediction(int uav) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  prediction_.Clear(uav);
}

bool Env::AtUgv(Pos p) const {
  const Pos ugv = ugv_cell();
  if (p == ugv) return true;
  // Where the UGV stands on an obstacle cell a UAV docks from a neighbouring cell.
  const int d = std::abs(p.row - ugv.row) + std::abs(p.col - ugv.col);
  return d == 1 && truth().Blocked(ugv);
}

void Env::Retire(int uav) {
  if (uav < 0 || uav >= n_) ThrowInput("UAV {} does not exist (the fleet has {})", uav, n_);
  const auto u = static_cast<size_t>(uav);
  if (!alive(uav)) ThrowInput("step {}: UAV {} has already left the mission", step_, uav);
  if (!AtUgv(pos(uav))) {
    ThrowInput("step {}: UAV {} at [{}, {}] is not on the UGV's cell [{}, {}]", step_, uav,
               pos(uav).row, pos(uav).col, ugv_cell().row, ugv_cell().col);
  }
  // Docked: the UGV reads everything the UAV saw itself.
  maps_.HandOver(uav, prediction_.flags(uav));
  fleet_.alive[u] = 0;
  fleet_.retired[u] = 1;
  links_.Drop(uav);
  ++metrics_.uavs_retired;
  maps_.Forget(uav);
  prediction_.ForgetPos(uav);
  if (!done_) FinishEpisodeIfDone();
}

}  // namespace sert::world
