// What SERT-DQN, MADQN, QMIX and VDN share as one learner family (see multi_agent_dqn.h):
// building the networks, buffers and mixer of the algorithm, acting, persistence, and the
// parts of a training step every algorithm runs (the target update, the primary targets, the
// sampling phase, the losses collected). The algorithms' steps are sert_dqn_step.cc,
// madqn_step.cc and qmix_vdn_step.cc.
#include "sert/agents/multi_agent_dqn.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sert/core/error.h"

namespace sert::agents {

namespace {

int NumNets(const LearnerConfig& cfg, int uavs) { return cfg.shared_network ? 1 : uavs; }
int Served(const LearnerConfig& cfg, int uavs) { return cfg.shared_network ? uavs : 1; }
// Columns of the union of next states: every primary batch and the joint batch (SERT-DQN),
// the joint batch (QMIX/VDN), none (MADQN).
int UnionColumns(Algo algo, const LearnerConfig& cfg, int uavs) {
  if (algo == Algo::kSert) return (NumNets(cfg, uavs) + 1) * cfg.batch_size;
  if (algo == Algo::kMadqn) return 0;
  return cfg.batch_size;
}

}  // namespace

MultiAgentDqn::MultiAgentDqn(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                             const world::World& world, uint64_t seed, int threads, LearnerUse use)
    : cfg_(cfg),
      choices_(ParseChoices(cfg)),
      rcfg_(EffectiveReplay(choices_.algo, rcfg)),
      rchoices_(replay::ParseChoices(rcfg_)),
      frame_(cfg.Frame()),
      n_(world.num_uavs()),
      rows_(world.rows()),
      cols_(world.cols()),
      state_size_(world::GlobalObsSize(rows_, cols_, n_, cfg.State())),
      batch_(cfg.batch_size),
      union_cols_(UnionColumns(choices_.algo, cfg, n_)),
      tasks_(threads),
      loss_(choices_.loss),
      nets_(cfg, n_, world::LocalObsSize(rows_, cols_, frame_), OnlineMax(cfg, n_, union_cols_),
            TargetMax(cfg, n_, union_cols_), seed,
            static_cast<float>(choices_.JointLoss() ? cfg.qmix_lr : cfg.lr)),
      sampler_(cfg, rcfg_, n_, NumNets(cfg, n_), batch_, obs_kind(), seed) {
  if (choices_.lambda_value == LambdaValue::kPerUav) v_scale_ = 1.0f / static_cast<float>(n_);
  const int served = Served(cfg, n_);
  const int x_cols = std::max(3 * batch_, served * batch_);
  const int xn_cols = std::max({3 * batch_, served * union_cols_, batch_});
  batches_.resize(static_cast<size_t>(nets_.count()));
  for (NetBatch& b : batches_) {
    b.samples.resize(static_cast<size_t>(batch_));
    b.x.resize(nets_.input_size(), x_cols);
    b.xn.resize(nets_.input_size(), xn_cols);
    b.mask.resize(kActions, xn_cols);
    b.dq.resize(kActions, batch_);
    b.int_dq.resize(kActions, served * batch_);
  }
  joint_.resize(static_cast<size_t>(batch_));
  values_.union_groups.resize(static_cast<size_t>(union_cols_));
  values_.union_count = union_cols_;
  values_.tmax.resize(static_cast<size_t>(n_));
  values_.q.resize(static_cast<size_t>(n_));
  const uint64_t mseed = DeriveSeed(seed, 300);
  acting_only_ = use == LearnerUse::kAct;
  if (acting_only_) {
    mixer_trained_ = false;
  } else if (choices_.algo == Algo::kSert) {
    sert_.emplace(cfg, loss_, n_, state_size_, batch_, nets_.count() + 1, mseed);
  } else if (choices_.JointLoss()) {
    joint_update_.emplace(choices_.algo, loss_, cfg, n_, state_size_, batch_, mseed);
  }
  act_x_.resize(nets_.input_size(), 1);
  sampler_.Attach(nets_, batches_);
  if (cfg.policy_average > 0) average_.emplace(nets_, Mixer());
}

// ---------------------------------------------------------------------------- acting

void MultiAgentDqn::QValues(const Env& env, int uav, std::array<float, 4>& q) {
  world::LocalScratch scratch;
  nets_.EncodeView(world::MakeLocalView(env, uav, obs_kind(), scratch, frame_), uav, act_x_.data());
  const auto out = nets_.net(nets_.NetOf(uav)).online.Forward(act_x_);
  for (int a = 0; a < kActions; ++a) q[static_cast<size_t>(a)] = out(a, 0);
}

bool MultiAgentDqn::ViewValues(std::span<const int> nets, std::span<const world::LocalView> views,
                               const world::GlobalView* global, std::span<std::array<float, 4>> q,
                               std::span<float> w) {
  SERT_CHECK(nets.size() == views.size() && q.size() >= views.size());
  for (size_t k = 0; k < views.size(); ++k) {
    SERT_CHECK(nets[k] >= 0 && nets[k] < n_);
    world::LocalView view = views[k];
    view.frame = frame_;  // the frame the networks were trained on
    nets_.EncodeView(view, nets[k], act_x_.data());
    const auto out = nets_.net(nets_.NetOf(nets[k])).online.Forward(act_x_);
    for (int a = 0; a < kActions; ++a) q[k][static_cast<size_t>(a)] = out(a, 0);
  }
  if (!sert_ || global == nullptr || !mixer_trained_) return false;
  sert_->ViewWeights(*global, w);
  return true;
}

Move MultiAgentDqn::Act(const Env& env, int uav, double epsilon, Rng& rng) {
  uint8_t legal = env.LegalMask(uav);
  if (cfg_.safe_moves) {
    world::LocalScratch scratch;
    legal = ActionMask(world::MakeLocalView(env, uav, obs_kind(), scratch), legal);
  }
  SERT_CHECK(legal != 0);
  if (epsilon > 0 && rng.Uniform() < epsilon) {
    const int count = __builtin_popcount(legal);
    int pick = static_cast<int>(rng.UniformInt(static_cast<uint32_t>(count)));
    for (int a = 0; a < kActions; ++a) {
      if ((legal >> a & 1) != 0 && pick-- == 0) return static_cast<Move>(a);
    }
  }
  std::array<float, 4> q{};
  QValues(env, uav, q);
  int best = -1;
  for (int a = 0; a < kActions; ++a) {
    if ((legal >> a & 1) == 0) continue;
    if (best < 0 || q[static_cast<size_t>(a)] > q[static_cast<size_t>(best)]) best = a;
  }
  return static_cast<Move>(best);
}

// ---------------------------------------------------------------------------- training

TrainStats MultiAgentDqn::TrainStep(const replay::TransitionStore& store, const Env& env) {
  SERT_CHECK(!acting_only_ && "a learner built for acting does not train");
  if (store.num_transition_groups() == 0) return {};
  return Step(store, &env, /*demo_only=*/false);
}

TrainStats MultiAgentDqn::PretrainStep(const replay::TransitionStore& store) {
  SERT_CHECK(!acting_only_ && "a learner built for acting does not train");
  if (store.num_demo_groups() == 0) {
    ThrowInput("learner: pre-training needs demonstrations in the replay store");
  }
  return Step(store, nullptr, /*demo_only=*/true);
}

void MultiAgentDqn::InitFrom(const std::string& path) {
  if (InitFromFile(path, Shape(), nets_, acting_only_ ? nullptr : Mixer())) {
    mixer_trained_ = true;
    if (sert_) sert_->SyncCopies();
  }
  if (average_) average_->Sync(nets_, Mixer());
}

TrainStats MultiAgentDqn::Step(const replay::TransitionStore& store, const Env* env,
                               bool demo_only) {
  SERT_CHECK(store.local_size() == nets_.obs_size());  // the store encodes in our frame
  sampler_.Bind(store);
  if (!pending_priorities_.empty()) {
    for (size_t k = 0; k < pending_priorities_.size(); ++k) {
      const PendingPriorities& pp = pending_priorities_[k];
      sampler_.priorities(static_cast<int>(k)).Load(pp.abs_td, pp.counters, pp.source);
    }
    pending_priorities_.clear();
  }
  store_ = &store;
  env_ = env;
  const long long step = train_steps_ + 1;
  sampler_.set_train_steps(train_steps_);
  TrainStats stats;
  switch (choices_.algo) {
    case Algo::kSert:
      stats = SertStep(step, demo_only);
      break;
    case Algo::kMadqn:
      stats = MadqnStep(step, demo_only);
      break;
    case Algo::kQmix:
    case Algo::kVdn:
      stats = JointStep(step, demo_only);
      break;
  }
  train_steps_ = step;
  const bool target_update = train_steps_ % cfg_.target_update_interval == 0;
  if (target_update || average_) {
    const auto t0 = Clock::now();
    if (target_update) UpdateTargets();
    if (average_) average_->Update(nets_, Mixer(), static_cast<float>(cfg_.policy_average));
    times_.sync_s += Seconds(t0);
  }
  stats.trained = true;
  store_ = nullptr;
  return stats;
}

void MultiAgentDqn::UpdateTargets() {
  const auto tau = static_cast<float>(cfg_.tau);
  nets_.SoftUpdateTargets(tau);
  if (sert_) sert_->SoftUpdateTarget(tau);
  if (joint_update_) joint_update_->SoftUpdateTarget(tau);
}

PrimaryTargets MultiAgentDqn::Targets(int k, double lambda) const {
  PrimaryTargets t;
  t.lambda = static_cast<float>(lambda);
  t.v_scale = v_scale_;
  if (lambda > 0) t.v_int = v_int_.data() + static_cast<size_t>(k) * static_cast<size_t>(batch_);
  t.margin = static_cast<float>(cfg_.margin);
  t.margin_weight =
      choices_.UsesDemonstrations() ? static_cast<float>(MarginWeightAt(cfg_, train_steps_)) : 0.0f;
  t.margin_costs = choices_.margin_costs;
  t.weighted = rchoices_.sampler == replay::SamplerKind::kPrioritized;
  return t;
}

void MultiAgentDqn::Primary(int k, double lambda, long long step) {
  UpdatePrimary(nets_, k, batches_[static_cast<size_t>(k)], *store_, loss_, Targets(k, lambda),
                step);
}

void MultiAgentDqn::SampleTask(int k, bool demo_only) {
  sampler_.SamplePrimary(k, nets_, batches_, env_, demo_only);
}

// Per-UAV networks draw in parallel; a shared network's batch is one task, since its draws
// share the network's buffers.
void MultiAgentDqn::RunSampling(bool demo_only, bool with_joint) {
  const int nets = nets_.count();
  tasks_.Run(nets + (with_joint ? 1 : 0), [&](int t) {
    if (t < nets) {
      SampleTask(t, demo_only);
    } else {
      sampler_.SampleJoint(joint_, demo_only);
    }
  });
}

TrainStats MultiAgentDqn::Collect(double intermediate_loss) {
  TrainStats s;
  double sum = 0, margin = 0;
  for (int k = 0; k < nets_.count(); ++k) {
    sum += batches_[static_cast<size_t>(k)].loss;
    margin += batches_[static_cast<size_t>(k)].margin_loss;
    sampler_.AfterUpdate(k, batches_[static_cast<size_t>(k)]);
  }
  s.primary_loss = sum / nets_.count();
  s.intermediate_loss = intermediate_loss;
  s.margin_loss = choices_.UsesDemonstrations() ? margin / nets_.count()
                                                : std::numeric_limits<double>::quiet_NaN();
  return s;
}

// ---------------------------------------------------------------------------- sizes, parts

replay::ReplayConfig MultiAgentDqn::EffectiveReplay(Algo algo, replay::ReplayConfig r) {
  if (algo == Algo::kMadqn) r.sampler = "independent";
  return r;
}

int MultiAgentDqn::TargetMax(const LearnerConfig& cfg, int uavs, int union_cols) {
  return std::max(3 * cfg.batch_size, Served(cfg, uavs) * union_cols);
}

int MultiAgentDqn::OnlineMax(const LearnerConfig& cfg, int uavs, int union_cols) {
  const int joint = Served(cfg, uavs) * cfg.batch_size;
  // Similarity TD candidates: up to 3 per slot; double DQN also runs the online network
  // on every next state the targets need.
  return cfg.double_q ? std::max(TargetMax(cfg, uavs, union_cols), joint)
                      : std::max(3 * cfg.batch_size, joint);
}

const MixerBundle* MultiAgentDqn::Mixer() const {
  if (sert_) return &sert_->bundle();
  if (joint_update_) return &joint_update_->bundle();
  return nullptr;
}

MixerBundle* MultiAgentDqn::Mixer() {
  if (sert_) return &sert_->bundle();
  if (joint_update_) return &joint_update_->bundle();
  return nullptr;
}

// ---------------------------------------------------------------------------- persistence

void MultiAgentDqn::SaveModel(const std::string& path,
                              const std::map<std::string, std::string>& metadata) const {
  SaveModelFile(path, metadata, Shape(), nets_, Mixer(), Average());
}

std::map<std::string, std::string> MultiAgentDqn::LoadModel(const std::string& path) {
  auto metadata = LoadModelFile(path, Shape(), nets_, Mixer(),
                                frame_.frame == world::ObsFrame::kWindow, &mixer_trained_);
  if (acting_only_) mixer_trained_ = false;
  if (sert_) sert_->SyncCopies();
  if (average_) average_->Sync(nets_, Mixer());
  return metadata;
}

void MultiAgentDqn::SetMovePrior(double beta) {
  if (!(beta >= 0 && beta <= kMaxMovePrior)) {
    ThrowInput("a move prior of {} is outside [0, {}]", beta, kMaxMovePrior);
  }
  if (beta != 0 && frame_.frame != world::ObsFrame::kWindow) {
    ThrowInput(
        "a move prior adds the window observation's move scalars to the Q-values: this "
        "learner's observation is \"{}\", not \"window\"",
        cfg_.observation);
  }
  cfg_.move_prior = beta;
  nets_.SetMovePrior(cfg_);
}

void MultiAgentDqn::SaveState(const std::string& path) const {
  SaveStateFile(path, Shape(), train_steps_, nets_, Mixer(), Average(), sampler_);
}

void MultiAgentDqn::LoadState(const std::string& path) {
  train_steps_ = LoadStateFile(path, Shape(), nets_, Mixer(), Average(), sampler_,
                               rchoices_.KeepsPriorities(), pending_priorities_);
  if (sert_) sert_->SyncCopies();
}

std::unique_ptr<Learner> MakeMultiAgentDqn(const LearnerConfig& cfg,
                                           const replay::ReplayConfig& rcfg,
                                           const world::World& world, uint64_t seed, int threads,
                                           LearnerUse use) {
  return std::make_unique<MultiAgentDqn>(cfg, rcfg, world, seed, threads, use);
}

std::unique_ptr<Learner> MakeLearner(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                                     const world::World& world, uint64_t seed, int threads,
                                     LearnerUse use) {
  return MakeMultiAgentDqn(cfg, rcfg, world, seed, threads, use);
}

}  // namespace sert::agents
