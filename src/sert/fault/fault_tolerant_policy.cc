// SERT-DQN+ and stale-view execution under faults (see fault_tolerant_policy.h; paper §4.5,
// §5.7).
#include "sert/fault/fault_tolerant_policy.h"

#include <algorithm>

#include "sert/core/error.h"
#include "sert/world/moves_and_collisions.h"
#include "sert/world/others_view.h"

namespace sert::fault {

using world::Env;
using world::LocalView;
using world::Move;
using world::Pos;

FaultTolerantPolicy::FaultTolerantPolicy(std::shared_ptr<agents::Learner> learner, PolicyBank bank,
                                         ExecutionMode mode, std::string name, bool loop_guard)
    : learner_(std::move(learner)),
      bank_(std::move(bank)),
      mode_(mode),
      name_(std::move(name)),
      kind_(learner_->obs_kind()),
      loop_guard_(loop_guard) {
  const agents::Algo algo = agents::ParseChoices(learner_->config()).algo;
  if (mode_ == ExecutionMode::kPlus && algo != agents::Algo::kSert) {
    ThrowInput("sert-dqn+ runs a SERT-DQN learner; this run's learner.algo is \"{}\"",
               learner_->config().algo);
  }
  for (const auto& [size, l] : bank_.learners()) {
    if (agents::ParseChoices(l->config()).algo != algo) {
      ThrowInput("policy bank: the learner for fleet size {} is {}, the fleet's is {}", size,
                 l->config().algo, learner_->config().algo);
    }
  }
  // SERT-DQN+ mixes with the intermediate network, whose output is one weight per UAV and whose
  // input the whole grid (unless it reads the summary state): a model flown on another fleet,
  // or on another grid with the grid's state, has none.
  auto needs_mixer = [&](const agents::Learner& l, int fleet) {
    if (mode_ != ExecutionMode::kPlus || l.MixerTrained()) return;
    ThrowInput(
        "sert-dqn+ needs the run's intermediate network for {} UAVs on this grid, and the run "
        "trained it for another grid or fleet size: fly sert-dqn here, train on this size, or "
        "train with learner.mixer_state = \"summary\" (a mixer for any grid; with "
        "learner.mixer_per_uav = true, for any fleet too)",
        fleet);
  };
  needs_mixer(*learner_, learner_->num_uavs());
  for (const auto& [size, l] : bank_.learners()) needs_mixer(*l, size);
}

void FaultTolerantPolicy::BeginEpisode(const Env& env, uint64_t seed) {
  (void)seed;  // greedy execution: no random choices
  const int n = env.num_uavs();
  SERT_CHECK(n == learner_->num_uavs());
  for (int i = 0; i < n; ++i) active_[static_cast<size_t>(i)] = env.alive(i) ? 1 : 0;
  flown_.fill(Networks{});
  SetAssignment(bank_.Assign(active_.data(), n, *learner_));
  started_step_ = -1;
  q_int_last_.fill(QRow{});
  cells_ = env.rows() * env.cols();
  predicted_.assign(static_cast<size_t>(n * cells_), 0);
  visited_.assign(static_cast<size_t>(n * cells_), 0);
  in_window_.fill(0);
  stats_ = PredictionStats{};
  guard_.Reset(n, env.rows(), env.cols());
  shadow_guard_.Reset(n, env.rows(), env.cols());
  replica_.Reset(n, env.rows(), env.cols());
  returning_.fill(0);
  first_lost_.fill(0);
}

void FaultTolerantPolicy::StartStep(const Env& env) {
  started_step_ = env.step();
  const int n = env.num_uavs();
  bool changed = false;
  for (int i = 0; i < n; ++i) {
    const uint8_t a = env.alive(i) ? 1 : 0;
    changed |= a != active_[static_cast<size_t>(i)];
    active_[static_cast<size_t>(i)] = a;
  }
  if (changed) SetAssignment(bank_.Assign(active_.data(), n, *learner_, &assign_));
  if (mode_ != ExecutionMode::kPlus) return;
  // The UGV's side of each UAV: what it broadcast to the ones it hears, and for a lost one the
  // shadow's move on the replica of the UAV's own view.
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    if (!env.alive(i) || returning_[u] != 0) continue;
    if (env.UgvHears(i)) {
      replica_.Heard(env, i);
      continue;
    }
    if (!env.UgvBelievedPos(i).Valid()) continue;  // never heard: nothing to start from
    first_lost_[u] = replica_.Advance(env, i) ? 1 : 0;
    world::LocalView view = replica_.View(env, i);
    const QRow q = Values(i, view);
    const QRow values = LostUavValues(q, q_int_last_[u], survivors_);
    const uint8_t legal = assign_.learner->ActionMask(view, replica_.Legal(env, i));
    replica_.Decide(
        i, loop_guard_ ? shadow_guard_.Choose(i, view, values, legal) : GreedyMove(values, legal));
  }
  Broadcast(env);
}

void FaultTolerantPolicy::SetAssignment(const NetworkAssignment& a) {
  assign_ = a;
  survivors_ = 0;
  for (int i = 0; i < learner_->num_uavs(); ++i) {
    const auto u = static_cast<size_t>(i);
    if (active_[u] == 0) continue;
    ++survivors_;
    flown_[u] = Networks{a.fleet, a.slot[u]};
  }
}

void FaultTolerantPolicy::Broadcast(const Env& env) {
  // The UGV's state S and every active UAV's state as the UGV holds it: uploaded by a UAV it
  // hears, its own shadow view for a lost one. Slots follow the assigned learner.
  const int fleet = assign_.fleet;
  int count = 0;
  for (int s = 0; s < fleet; ++s) {
    const auto k = static_cast<size_t>(s);
    const int i = assign_.uav_of_slot[k];
    const bool heard = i >= 0 && env.UgvHears(i);
    const bool shadowed = i >= 0 && !heard && replica_.lost(i);
    positions_[k] = shadowed ? replica_.pos(i) : i >= 0 ? env.UgvBelievedPos(i) : world::kNoPos;
    // A UAV lost since before the UGV first heard it has no position to shadow from: its slot
    // stays out of Q_int (as a failed one's) until the UGV hears it.
    slot_active_[k] = heard || positions_[k].Valid() ? 1 : 0;
    if (slot_active_[k] == 0) continue;
    if (heard) {
      views_[static_cast<size_t>(count)] =
          world::MakeLocalView(env, i, kind_, scratch_[static_cast<size_t>(count)]);
      legal_[k] = assign_.learner->ActionMask(views_[static_cast<size_t>(count)], env.LegalMask(i));
    } else if (shadowed) {
      views_[static_cast<size_t>(count)] = replica_.View(env, i);
      legal_[k] =
          assign_.learner->ActionMask(views_[static_cast<size_t>(count)], replica_.Legal(env, i));
    } else {
      views_[static_cast<size_t>(count)] = ShadowView(env, i, scratch_[static_cast<size_t>(count)]);
      legal_[k] = assign_.learner->ActionMask(views_[static_cast<size_t>(count)],
                                              ShadowLegal(env, env.UgvBelievedPos(i)));
    }
    nets_[static_cast<size_t>(count)] = s;
    ++count;
  }
  world::GlobalView g;
  g.rows = env.rows();
  g.cols = env.cols();
  g.uavs = fleet;
  g.cdm = env.ugv_broadcast_cdm();
  g.positions = positions_.data();
  g.endurance_left = env.endurance_left();
  std::array<QRow, world::kMaxUavs> packed{};
  const bool mixer = assign_.learner->ViewValues(
      std::span<const int>(nets_.data(), static_cast<size_t>(count)),
      std::span<const LocalView>(views_.data(), static_cast<size_t>(count)), &g,
      std::span<QRow>(packed.data(), static_cast<size_t>(count)),
      std::span<float>(w_.data(), static_cast<size_t>(fleet)));
  SERT_CHECK(mixer);
  for (int k = 0; k < count; ++k) {
    q_[static_cast<size_t>(nets_[static_cast<size_t>(k)])] = packed[static_cast<size_t>(k)];
  }
  const auto slots = static_cast<size_t>(fleet);
  for (int s = 0; s < fleet; ++s) {
    const int i = assign_.uav_of_slot[static_cast<size_t>(s)];
    if (i < 0 || !env.UgvHears(i)) continue;  // a lost UAV keeps the last one it heard
    q_int_last_[static_cast<size_t>(i)] = IntermediateValues(
        std::span<const QRow>(q_.data(), slots), std::span<const float>(w_.data(), slots),
        std::span<const uint8_t>(legal_.data(), slots),
        std::span<const uint8_t>(slot_active_.data(), slots), s);
  }
}

QRow FaultTolerantPolicy::Values(int uav, const LocalView& view) {
  const int net = assign_.slot[static_cast<size_t>(uav)];
  SERT_CHECK(net >= 0);
  QRow q{};
  assign_.learner->ViewValues(std::span<const int>(&net, 1), std::span<const LocalView>(&view, 1),
                              nullptr, std::span<QRow>(&q, 1), {});
  return q;
}

Move FaultTolerantPolicy::Act(const Env& env, int uav) {
  if (env.step() != started_step_) StartStep(env);
  world::LocalScratch scratch;
  const LocalView view = world::MakeLocalView(env, uav, kind_, scratch);
  const QRow q = Values(uav, view);
  const uint8_t legal = assign_.learner->ActionMask(view, env.LegalMask(uav));
  const bool heard = env.UgvHears(uav);
  const QRow values = mode_ == ExecutionMode::kPlus && !heard
                          ? LostUavValues(q, q_int_last_[static_cast<size_t>(uav)], survivors_)
                          : q;
  const Move move =
      loop_guard_ ? guard_.Choose(uav, view, values, legal) : GreedyMove(values, legal);
  if (mode_ == ExecutionMode::kPlus && heard) {
    replica_.HeardTarget(uav, world::Apply(env.pos(uav), move));  // uploaded with the move
  }
  return move;
}

uint8_t FaultTolerantPolicy::ActionMaskOf(const Env& env, int uav) const {
  world::LocalScratch scratch;
  const LocalView view = world::MakeLocalView(env, uav, kind_, scratch);
  return assign_.learner->ActionMask(view, env.LegalMask(uav));
}

void FaultTolerantPolicy::UseMove(const Env& env, int uav, Move move) {
  if (mode_ == ExecutionMode::kPlus && env.UgvHears(uav)) {
    replica_.HeardTarget(uav, world::Apply(env.pos(uav), move));
  }
}

LocalView FaultTolerantPolicy::ShadowView(const Env& env, int uav,
                                          world::LocalScratch& scratch) const {
  SERT_CHECK(env.UgvBelievedPos(uav).Valid());  // a view needs a position to centre on
  LocalView v;
  v.rows = env.rows();
  v.cols = env.cols();
  v.cdm = env.ugv_broadcast_cdm();
  v.self = env.UgvBelievedPos(uav);
  world::SeeOthers(env, world::Observer::kUgvShadow, uav, scratch, v);
  v.endurance_left = env.endurance_left();
  v.connected = false;
  v.idle_steps = replica_.idle_steps(uav);  // as the UGV last heard it
  return v;
}

uint8_t FaultTolerantPolicy::ShadowLegal(const Env& env, Pos p) const {
  // Env::LegalMask on the UGV's view.
  return world::LegalMoves(env.rows(), env.cols(), p, env.ugv_broadcast_cdm(),
                           env.world().config().rules.mask_known_obstacles);
}

void FaultTolerantPolicy::BeforeStep(Env& env, const uint8_t* returning) {
  if (mode_ != ExecutionMode::kPlus) return;
  for (int j = 0; j < env.num_uavs(); ++j) {
    const auto u = static_cast<size_t>(j);
    returning_[u] = returning[u];
    if (!env.alive(j) || env.UgvHears(j)) continue;
    if (returning[u] != 0) {
      // Turned home: its prediction layer goes, and the window's counts close here.
      if (env.PredictedPos(j).Valid()) env.ClearPrediction(j);
      if (in_window_[u] != 0) CloseWindow(j);
      continue;
    }
    if (!replica_.lost(j)) continue;  // never heard: nothing to predict from
    // The cell the replica is in (on the loss window's first step the UGV did not hear the
    // UAV enter it) and the one the shadow flies it to in this step: the exchange broadcasts
    // them, so the others decide the next step with the UAV where it will be.
    if (first_lost_[u] != 0) env.Predict(j, replica_.pos(j));
    env.Predict(j, replica_.next(j));
    const size_t base = u * static_cast<size_t>(cells_);
    if (in_window_[u] == 0) {
      in_window_[u] = 1;
      std::fill_n(&predicted_[base], cells_, 0);
      std::fill_n(&visited_[base], cells_, 0);
      visited_[base + static_cast<size_t>(env.truth().Index(env.pos(j)))] = 1;
    }
    if (first_lost_[u] != 0) {
      predicted_[base + static_cast<size_t>(env.truth().Index(replica_.pos(j)))] = 1;
    }
    predicted_[base + static_cast<size_t>(env.truth().Index(replica_.next(j)))] = 1;
    first_lost_[u] = 0;
  }
}

void FaultTolerantPolicy::CloseWindow(int uav) {
  const auto u = static_cast<size_t>(uav);
  in_window_[u] = 0;
  const uint8_t* pred = &predicted_[u * static_cast<size_t>(cells_)];
  const uint8_t* seen = &visited_[u * static_cast<size_t>(cells_)];
  for (int c = 0; c < cells_; ++c) {
    if (pred[c] == 0) continue;
    ++stats_.predicted_cells;
    if (seen[c] == 0) ++stats_.wrong_predictions;
  }
}

void FaultTolerantPolicy::EndStep(const Env& env) {
  for (int j = 0; j < env.num_uavs(); ++j) {
    const auto u = static_cast<size_t>(j);
    if (in_window_[u] == 0) continue;
    if (env.alive(j)) {
      visited_[u * static_cast<size_t>(cells_) +
               static_cast<size_t>(env.truth().Index(env.pos(j)))] = 1;
    }
    if (!env.alive(j) || env.UgvHears(j) || env.done()) CloseWindow(j);
  }
}

}  // namespace sert::fault
