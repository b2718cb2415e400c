// SERT-DQN, MADQN, QMIX and VDN as one learner family (see multi_agent_dqn.h).
#include "sert/agents/multi_agent_dqn.h"

#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <functional>

#include "sert/agents/q_network.h"
#include "sert/core/error.h"
#include "sert/core/safetensors.h"
#include "sert/core/thread_pool.h"
#include "sert/nn/loss.h"
#include "sert/nn/mixers.h"
#include "sert/nn/param_io.h"

namespace sert::agents {

namespace {

using nn::Matrix;
using replay::TransitionId;
using replay::TransitionStore;
constexpr int kActions = world::kNumMoves;

enum class Algo { kSert, kMadqn, kQmix, kVdn };

Algo ParseAlgo(const std::string& name) {
  if (name == "sert-dqn") return Algo::kSert;
  if (name == "madqn") return Algo::kMadqn;
  if (name == "qmix") return Algo::kQmix;
  if (name == "vdn") return Algo::kVdn;
  ThrowInput("learner.algo = \"{}\" is not one of: sert-dqn, madqn, qmix, vdn", name);
}

void CheckFinite(double loss, const std::string& network, long long step) {
  if (!std::isfinite(loss)) {
    throw NumericError(fmt::format("training diverged: the {} loss is {} at training step {}",
                                   network, loss, step));
  }
}

// The mixer with its target and optimiser (SERT hypernetwork, QMIX or VDN).
struct MixerBundle {
  std::unique_ptr<nn::ParamStore> store = std::make_unique<nn::ParamStore>();
  std::unique_ptr<nn::ParamStore> target_store = std::make_unique<nn::ParamStore>();
  std::unique_ptr<nn::Mixer> online;
  std::unique_ptr<nn::Mixer> target;
  std::unique_ptr<nn::Adam> adam;  // null for VDN (no parameters)
};

class MultiAgentDqn final : public Learner, private replay::TdErrorFn {
 public:
  MultiAgentDqn(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                const world::World& world, uint64_t seed, int threads)
      : cfg_(cfg),
        rcfg_(rcfg),
        algo_(ParseAlgo(cfg.algo)),
        n_(world.num_uavs()),
        rows_(world.rows()),
        cols_(world.cols()),
        in_(world::LocalObsSize(rows_, cols_, cfg.Frame())),
        state_size_(world::GlobalObsSize(rows_, cols_, n_)),
        batch_(cfg.batch_size),
        union_cols_((n_ + 1) * cfg.batch_size),
        pool_(threads),
        int_rng_(DeriveSeed(seed, 99)),
        loss_(cfg.loss == "huber" ? nn::TdLoss::kHuber : nn::TdLoss::kMse) {
    if (algo_ == Algo::kMadqn) rcfg_.sampler = "independent";  // MADQN: own replay only
    if (cfg.lambda_value == "per_uav") v_scale_ = 1.0f / static_cast<float>(n_);
    std::vector<int> sizes = {in_};
    sizes.insert(sizes.end(), cfg.hidden.begin(), cfg.hidden.end());
    sizes.push_back(kActions);
    const int target_max = std::max(union_cols_, 3 * batch_);
    // Similarity TD candidates: up to 3 per slot; double DQN also runs the online network
    // on every next state the targets need.
    const int online_max = cfg.double_q ? target_max : 3 * batch_;
    const float lr = static_cast<float>(JointLoss() ? cfg.qmix_lr : cfg.lr);
    for (int i = 0; i < n_; ++i) {
      auto u = std::make_unique<Uav>();
      u->net = std::make_unique<QNetwork>(fmt::format("uav{}", i), sizes, online_max, target_max,
                                          DeriveSeed(seed, 200 + static_cast<uint64_t>(i)), lr,
                                          static_cast<float>(cfg.grad_clip));
      u->rng.Seed(DeriveSeed(seed, 100 + static_cast<uint64_t>(i)));
      u->batch.resize(static_cast<size_t>(batch_));
      u->x.resize(in_, 3 * batch_);
      u->xn.resize(in_, target_max);
      u->mask.resize(kActions, target_max);
      u->dq.resize(kActions, batch_);
      u->current.resize(static_cast<size_t>(in_));
      u->union_tmax.resize(static_cast<size_t>(union_cols_));
      u->int_q.resize(static_cast<size_t>(batch_));
      u->int_dq.resize(kActions, batch_);
      uavs_.push_back(std::move(u));
    }
    if (algo_ != Algo::kMadqn) BuildMixer(seed);
    act_x_.resize(in_, 1);
    int_batch_.resize(static_cast<size_t>(batch_));
    union_groups_.resize(static_cast<size_t>(union_cols_));
    s_.resize(state_size_, batch_);
    su_.resize(state_size_, union_cols_);
    qs_.resize(n_, batch_);
    tq_.resize(n_, batch_);
    v_int_.resize(static_cast<size_t>(union_cols_));
  }

  const LearnerConfig& config() const override { return cfg_; }
  world::ObsKind obs_kind() const override {
    return algo_ == Algo::kMadqn ? world::ObsKind::kLocalOnly : world::ObsKind::kLocal;
  }
  int num_uavs() const override { return n_; }
  long long train_steps() const override { return train_steps_; }

  void QValues(const Env& env, int uav, std::array<float, 4>& q) override {
    world::LocalScratch scratch;
    world::EncodeLocal(world::MakeLocalView(env, uav, obs_kind(), scratch, cfg_.Frame()),
                       act_x_.data());
    const auto out = uavs_[static_cast<size_t>(uav)]->net->online.Forward(act_x_);
    for (int a = 0; a < kActions; ++a) q[static_cast<size_t>(a)] = out(a, 0);
  }

  // ---- execution on caller-built views (fault/: SERT-DQN+, the policy bank) ----
  bool ViewValues(std::span<const int> nets, std::span<const world::LocalView> views,
                  const world::GlobalView* global, std::span<std::array<float, 4>> q,
                  std::span<float> w) override {
    SERT_CHECK(nets.size() == views.size() && q.size() >= views.size());
    for (size_t k = 0; k < views.size(); ++k) {
      SERT_CHECK(nets[k] >= 0 && nets[k] < n_);
      world::LocalView view = views[k];
      view.frame = cfg_.Frame();  // the frame the networks were trained on
      world::EncodeLocal(view, act_x_.data());
      const auto out = uavs_[static_cast<size_t>(nets[k])]->net->online.Forward(act_x_);
      for (int a = 0; a < kActions; ++a) q[k][static_cast<size_t>(a)] = out(a, 0);
    }
    if (algo_ != Algo::kSert || global == nullptr) return false;
    SERT_CHECK(global->uavs == n_ && static_cast<int>(w.size()) >= n_);
    if (view_s_.rows() != state_size_) view_s_.resize(state_size_, 1);  // once
    world::EncodeGlobal(*global, view_s_.data());
    const auto wts = static_cast<nn::SertMixer&>(*mixer_.online).ComputeWeights(view_s_);
    for (int i = 0; i < n_; ++i) w[static_cast<size_t>(i)] = wts(i, 0);
    return true;
  }

 private:
  Matrix view_s_;  // [S, 1] the global state of ViewValues

 public:
  Move Act(const Env& env, int uav, double epsilon, Rng& rng) override {
    const uint8_t legal = env.LegalMask(uav);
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

  TrainStats TrainStep(const TransitionStore& store, const Env& env) override {
    if (samplers_.empty() || sampler_store_ != &store) {
      // The samplers hold a reference to their store: rebuild them for another one.
      samplers_.clear();
      for (int i = 0; i < n_; ++i)
        samplers_.push_back(std::make_unique<replay::Sampler>(rcfg_, store));
      sampler_store_ = &store;
    }
    SERT_CHECK(store.local_size() == in_);  // the store encodes in the learner's frame
    store_ = &store;
    env_ = &env;
    TrainStats stats;
    if (store.num_transition_groups() == 0) return stats;
    const long long step = train_steps_ + 1;
    switch (algo_) {
      case Algo::kSert:
        stats = SertStep(step);
        break;
      case Algo::kMadqn:
        stats = MadqnStep(step);
        break;
      case Algo::kQmix:
      case Algo::kVdn:
        stats = JointStep(step);
        break;
    }
    train_steps_ = step;
    if (train_steps_ % cfg_.target_update_interval == 0) UpdateTargets();
    stats.trained = true;
    store_ = nullptr;
    return stats;
  }

  // ---- persistence ----
  void SaveModel(const std::string& path,
                 const std::map<std::string, std::string>& metadata) const override {
    SafetensorsFile file;
    file.metadata = metadata;
    AddShapeMetadata(file);
    for (int i = 0; i < n_; ++i) {
      nn::AppendParams(*uavs_[static_cast<size_t>(i)]->net->online_store, false, UavPrefix(i),
                       file);
    }
    if (mixer_.online && mixer_.store->Size() > 0)
      nn::AppendParams(*mixer_.store, false, "mixer.", file);
    WriteSafetensors(path, file);
  }

  std::map<std::string, std::string> LoadModel(const std::string& path) override {
    const SafetensorsFile file = ReadSafetensors(path);
    CheckShapeMetadata(file, path);
    for (int i = 0; i < n_; ++i) {
      auto& net = *uavs_[static_cast<size_t>(i)]->net;
      nn::CopyParams(file, UavPrefix(i), path, *net.online_store);
      nn::HardUpdate(*net.online_store, *net.target_store);
    }
    if (mixer_.online && mixer_.store->Size() > 0) {
      nn::CopyParams(file, "mixer.", path, *mixer_.store);
      nn::HardUpdate(*mixer_.store, *mixer_.target_store);
      SyncTargetCopies();
    }
    return file.metadata;
  }

  void SaveState(const std::string& path) const override {
    SafetensorsFile file;
    AddShapeMetadata(file);
    file.metadata["train_steps"] = std::to_string(train_steps_);
    file.metadata["int_rng"] = RngString(int_rng_);
    for (int i = 0; i < n_; ++i) {
      const Uav& u = *uavs_[static_cast<size_t>(i)];
      const std::string p = UavPrefix(i);
      nn::AppendParams(*u.net->online_store, false, p, file);
      nn::AppendParams(*u.net->target_store, false, p + "target.", file);
      AppendAdam(u.net->adam, p + "adam.", file);
      file.metadata[p + "rng"] = RngString(u.rng);
    }
    if (mixer_.online && mixer_.store->Size() > 0) {
      nn::AppendParams(*mixer_.store, false, "mixer.", file);
      nn::AppendParams(*mixer_.target_store, false, "mixer.target.", file);
      if (mixer_.adam) AppendAdam(*mixer_.adam, "mixer.adam.", file);
    }
    WriteSafetensors(path, file);
  }

  void LoadState(const std::string& path) override {
    const SafetensorsFile file = ReadSafetensors(path);
    CheckShapeMetadata(file, path);
    train_steps_ = std::stoll(Meta(file, "train_steps", path));
    int_rng_.SetState(ParseRng(Meta(file, "int_rng", path), path));
    for (int i = 0; i < n_; ++i) {
      Uav& u = *uavs_[static_cast<size_t>(i)];
      const std::string p = UavPrefix(i);
      nn::CopyParams(file, p, path, *u.net->online_store);
      nn::CopyParams(file, p + "target.", path, *u.net->target_store);
      LoadAdam(file, p + "adam.", path, u.net->adam);
      u.rng.SetState(ParseRng(Meta(file, p + "rng", path), path));
    }
    if (mixer_.online && mixer_.store->Size() > 0) {
      nn::CopyParams(file, "mixer.", path, *mixer_.store);
      nn::CopyParams(file, "mixer.target.", path, *mixer_.target_store);
      if (mixer_.adam) LoadAdam(file, "mixer.adam.", path, *mixer_.adam);
      SyncTargetCopies();
    }
  }

 private:
  struct Uav {
    std::unique_ptr<QNetwork> net;
    Rng rng;
    std::vector<TransitionId> batch;
    Matrix x;                       // [in, 3B] states
    Matrix xn;                      // [in, max((N+1)B, 3B)] next states
    nn::MaskMatrix mask;            // legal moves of the next states
    Matrix dq;                      // [4, B]
    Matrix int_dq;                  // [4, B] (joint losses)
    std::vector<float> current;     // the UAV's current state (similarity)
    std::vector<float> union_tmax;  // max_a Q^t of this UAV on every union next state
    std::vector<float> int_q;       // Q_j(s_j, a_j) on the joint batch
    std::vector<float> pred, target, grad, tmax;
    std::vector<int32_t> actions;
    std::vector<int32_t> argmax;  // double DQN: the online network's a' per next state
    double loss = 0;
  };

  bool JointLoss() const { return algo_ == Algo::kQmix || algo_ == Algo::kVdn; }
  static std::string UavPrefix(int i) { return fmt::format("uav{}.", i); }

  void BuildMixer(uint64_t seed) {
    const int max_batch = std::max(union_cols_, batch_);
    const uint64_t mseed = DeriveSeed(seed, 300);
    if (algo_ == Algo::kSert) {
      nn::SertMixerOptions o;
      o.hidden = cfg_.mixer_hidden;
      auto online = std::make_unique<nn::SertMixer>(*mixer_.store, "mixer", n_, state_size_,
                                                    max_batch, mseed, o);
      auto target = std::make_unique<nn::SertMixer>(*mixer_.target_store, "mixer", n_, state_size_,
                                                    max_batch, mseed, o);
      nn::AdamOptions ao;
      ao.lr = static_cast<float>(cfg_.mixer_hidden_lr);
      ao.group_lr = online->GroupLearningRates(static_cast<float>(cfg_.mixer_hidden_lr),
                                               static_cast<float>(cfg_.mixer_output_lr));
      ao.max_grad_norm = static_cast<float>(cfg_.grad_clip);
      mixer_.adam = std::make_unique<nn::Adam>(*mixer_.store, ao);
      mixer_.online = std::move(online);
      mixer_.target = std::move(target);
      for (int k = 0; k <= n_; ++k) {
        copy_stores_.push_back(std::make_unique<nn::ParamStore>());
        target_copies_.push_back(std::make_unique<nn::SertMixer>(*copy_stores_.back(), "mixer", n_,
                                                                 state_size_, batch_, mseed, o));
      }
    } else if (algo_ == Algo::kQmix) {
      mixer_.online = std::make_unique<nn::QmixMixer>(*mixer_.store, "mixer", n_, state_size_,
                                                      max_batch, mseed, cfg_.qmix_embed);
      mixer_.target = std::make_unique<nn::QmixMixer>(
          *mixer_.target_store, "mixer", n_, state_size_, max_batch, mseed, cfg_.qmix_embed);
      nn::AdamOptions ao;
      ao.lr = static_cast<float>(cfg_.qmix_lr);
      ao.max_grad_norm = static_cast<float>(cfg_.grad_clip);
      mixer_.adam = std::make_unique<nn::Adam>(*mixer_.store, ao);
    } else {
      mixer_.online = std::make_unique<nn::VdnMixer>(n_, state_size_, max_batch);
      mixer_.target = std::make_unique<nn::VdnMixer>(n_, state_size_, max_batch);
    }
    if (mixer_.store->Size() > 0) nn::HardUpdate(*mixer_.store, *mixer_.target_store);
    SyncTargetCopies();
  }

  // pool_.Run, but when tasks throw (e.g. NumericError in two UAVs' updates) the error of
  // the lowest task index is rethrown, whatever the thread count or timing, so that the
  // message naming the network is deterministic. Every task runs to its end.
  void RunTasks(int count, const std::function<void(int)>& fn) {
    task_errors_.resize(
        static_cast<size_t>(std::max<int>(count, static_cast<int>(task_errors_.size()))));
    pool_.Run(count, [&](int t) {
      try {
        fn(t);
      } catch (...) {
        task_errors_[static_cast<size_t>(t)] = std::current_exception();
      }
    });
    std::exception_ptr first;
    for (int t = 0; t < count; ++t) {
      auto& e = task_errors_[static_cast<size_t>(t)];
      if (e && !first) first = e;
      e = nullptr;
    }
    if (first) std::rethrow_exception(first);
  }

  void SyncTargetCopies() {
    for (auto& c : copy_stores_) nn::HardUpdate(*mixer_.target_store, *c);
  }

  void UpdateTargets() {
    const auto tau = static_cast<float>(cfg_.tau);
    for (auto& u : uavs_) nn::SoftUpdate(*u->net->online_store, *u->net->target_store, tau);
    if (mixer_.online && mixer_.store->Size() > 0)
      nn::SoftUpdate(*mixer_.store, *mixer_.target_store, tau);
    SyncTargetCopies();
  }

  // ---- shared pieces ----

  // The bootstrap value of the next states in u.xn[:, :cols] (legal moves in u.mask):
  // max_a Q^t(s', a), or with double_q Q^t(s', argmax_a Q(s', a)). Uses the online network's
  // buffers, so call it before the online forward pass a backward pass needs.
  void BootstrapValues(Uav& u, int cols, std::vector<float>& out) {
    out.resize(static_cast<size_t>(cols));
    const auto m = u.mask.leftCols(cols);
    const nn::ConstMaskRef mref(m);
    const std::span<float> values(out.data(), out.size());
    if (!cfg_.double_q) {
      nn::MaxOverActions(u.net->target.Forward(u.xn.leftCols(cols)), &mref, values);
      return;
    }
    u.argmax.resize(static_cast<size_t>(cols));
    nn::MaxOverActions(u.net->online.Forward(u.xn.leftCols(cols)), &mref, values,
                       std::span<int32_t>(u.argmax.data(), u.argmax.size()));
    const auto qt = u.net->target.Forward(u.xn.leftCols(cols));
    for (int b = 0; b < cols; ++b)
      out[static_cast<size_t>(b)] = qt(u.argmax[static_cast<size_t>(b)], b);
  }

  // TdErrorFn for the similarity sampler: |r + γ(1-d) max_a Q_i^t(s', a) − Q_i(s, a)| with
  // UAV `uav`'s networks, on transitions of any UAV.
  void AbsTdErrors(int uav, std::span<const TransitionId> ids, std::span<float> out) override {
    Uav& u = *uavs_[static_cast<size_t>(uav)];
    const TransitionStore& store = *store_;
    const int cols = static_cast<int>(ids.size());
    EncodeTransitions(u, ids);
    BootstrapValues(u, cols, u.tmax);
    const auto q = u.net->online.Forward(u.x.leftCols(cols));
    const auto gamma = static_cast<float>(cfg_.gamma);
    for (int b = 0; b < cols; ++b) {
      const TransitionId id = ids[static_cast<size_t>(b)];
      const float done = store.Terminal(id.group, id.uav) ? 1.0f : 0.0f;
      const float y =
          store.Reward(id.group, id.uav) + gamma * (1 - done) * u.tmax[static_cast<size_t>(b)];
      out[static_cast<size_t>(b)] = std::abs(y - q(store.Action(id.group, id.uav), b));
    }
  }

  // Phase a for one UAV: its primary batch.
  void SamplePrimary(int i, const Env* env) {
    Uav& u = *uavs_[static_cast<size_t>(i)];
    const float* current = nullptr;
    if (rcfg_.sampler == "similarity") {
      // UAV i's current local state s_i (paper §4.4), as it would observe it now.
      world::LocalScratch scratch;
      world::EncodeLocal(world::MakeLocalView(*env, i, obs_kind(), scratch, cfg_.Frame()),
                         u.current.data());
      current = u.current.data();
    }
    samplers_[static_cast<size_t>(i)]->SampleBatch(i, current, this, u.rng, u.batch);
  }

  void SampleJoint() {
    for (int b = 0; b < batch_; ++b)
      int_batch_[static_cast<size_t>(b)] = store_->SampleGroup(int_rng_);
  }

  // One primary update of UAV i on its batch, with the target blend
  //   y = r + γ(1-d)[λ v_int + (1-λ) max_a Q_i^t(s', a)]   (λ = 0 for MADQN).
  // With `add_intermediate` (intermediate_trains_primary), the intermediate loss's gradient
  // dL_int/dθ_i (dqs_copy_, from IntermediateUpdate) is added to the primary loss's gradient
  // and the network takes ONE optimiser step on the sum, both evaluated at the parameters of
  // the start of the training step (as a joint loss would be).
  // States into u.x, next states into u.xn and their legal moves into u.mask, one column per
  // transition (the transition's own UAV's view, whichever network evaluates it).
  void EncodeTransitions(Uav& u, std::span<const TransitionId> ids) const {
    const TransitionStore& store = *store_;
    for (int b = 0; b < static_cast<int>(ids.size()); ++b) {
      const TransitionId id = ids[static_cast<size_t>(b)];
      const int64_t next = store.Next(id.group);
      store.EncodeLocal(id.group, id.uav, u.x.col(b).data());
      store.EncodeLocal(next, id.uav, u.xn.col(b).data());
      const uint8_t legal = store.LegalMask(next, id.uav);
      for (int a = 0; a < kActions; ++a) u.mask(a, b) = static_cast<uint8_t>(legal >> a & 1);
    }
  }

  void UpdatePrimary(int i, double lambda, long long step, bool add_intermediate = false) {
    Uav& u = *uavs_[static_cast<size_t>(i)];
    const TransitionStore& store = *store_;
    u.net->online_store->ZeroGrad();
    if (add_intermediate) IntermediateGradIntoAgent(i);
    EncodeTransitions(u, u.batch);
    BootstrapValues(u, batch_, u.tmax);
    const auto q = u.net->online.Forward(u.x.leftCols(batch_));
    u.pred.resize(static_cast<size_t>(batch_));
    u.target.resize(static_cast<size_t>(batch_));
    u.grad.resize(static_cast<size_t>(batch_));
    const auto gamma = static_cast<float>(cfg_.gamma);
    const auto lam = static_cast<float>(lambda);
    for (int b = 0; b < batch_; ++b) {
      const TransitionId id = u.batch[static_cast<size_t>(b)];
      const float done = store.Terminal(id.group, id.uav) ? 1.0f : 0.0f;
      float boot = u.tmax[static_cast<size_t>(b)];
      if (lam > 0)
        boot = lam * v_int_[static_cast<size_t>(i * batch_ + b)] * v_scale_ + (1 - lam) * boot;
      u.target[static_cast<size_t>(b)] = store.Reward(id.group, id.uav) + gamma * (1 - done) * boot;
      u.pred[static_cast<size_t>(b)] = q(store.Action(id.group, id.uav), b);
    }
    u.loss = nn::ComputeLoss(loss_, u.pred, u.target, u.grad);
    CheckFinite(u.loss, fmt::format("primary network of UAV {}", i), step);
    std::vector<int32_t>& acts = u.actions;
    acts.resize(static_cast<size_t>(batch_));
    for (int b = 0; b < batch_; ++b) {
      const TransitionId id = u.batch[static_cast<size_t>(b)];
      acts[static_cast<size_t>(b)] = store.Action(id.group, id.uav);
    }
    nn::ScatterActions(u.grad, acts, u.dq);
    u.net->online.Backward(u.dq);  // accumulates onto the intermediate gradient, if any
    u.net->adam.Step();
  }

  // Accumulates dQ_int/dq_j (dqs_copy_) through agent network j on the joint batch.
  void IntermediateGradIntoAgent(int j) {
    Uav& u = *uavs_[static_cast<size_t>(j)];
    const TransitionStore& store = *store_;
    for (int b = 0; b < batch_; ++b)
      store.EncodeLocal(int_batch_[static_cast<size_t>(b)], j, u.x.col(b).data());
    u.net->online.Forward(u.x.leftCols(batch_));
    u.int_dq.setZero();
    for (int b = 0; b < batch_; ++b) {
      const int64_t g = int_batch_[static_cast<size_t>(b)];
      if (store.Alive(g, j)) u.int_dq(store.Action(g, j), b) = dqs_copy_(j, b);
    }
    u.net->online.Backward(u.int_dq);
  }

  // Phase b, per UAV network j: max_a Q_j^t on every union next state and Q_j(s_j, a_j) on
  // the joint batch.
  void UnionTargets(int j, int union_count, bool want_int_q) {
    Uav& u = *uavs_[static_cast<size_t>(j)];
    const TransitionStore& store = *store_;
    for (int k = 0; k < union_count; ++k) {
      const int64_t g = union_groups_[static_cast<size_t>(k)];
      store.EncodeLocal(g, j, u.xn.col(k).data());
      const uint8_t legal = store.Alive(g, j) ? store.LegalMask(g, j) : uint8_t{0xF};
      for (int a = 0; a < kActions; ++a) u.mask(a, k) = static_cast<uint8_t>(legal >> a & 1);
    }
    BootstrapValues(u, union_count, u.union_tmax);
    for (int k = 0; k < union_count; ++k) {
      if (!store.Alive(union_groups_[static_cast<size_t>(k)], j))
        u.union_tmax[static_cast<size_t>(k)] = 0;
    }
    if (!want_int_q) return;
    for (int b = 0; b < batch_; ++b)
      store.EncodeLocal(int_batch_[static_cast<size_t>(b)], j, u.x.col(b).data());
    const auto q = u.net->online.Forward(u.x.leftCols(batch_));
    for (int b = 0; b < batch_; ++b) {
      const int64_t g = int_batch_[static_cast<size_t>(b)];
      u.int_q[static_cast<size_t>(b)] = store.Alive(g, j) ? q(store.Action(g, j), b) : 0.0f;
    }
  }

  void EncodeStates(const int64_t* groups, int count, Matrix& out, int first_col = 0) {
    for (int k = 0; k < count; ++k) store_->EncodeGlobal(groups[k], out.col(first_col + k).data());
  }

  // ---- SERT-DQN ----
  TrainStats SertStep(long long step) {
    // a. batches: each UAV's primary batch (similarity TD errors with its own networks) and
    //    the joint batch of the intermediate network.
    RunTasks(n_ + 1, [&](int t) {
      if (t < n_) {
        SamplePrimary(t, env_);
      } else {
        SampleJoint();
      }
    });
    // The union of next states the targets need: every primary batch, then the joint batch.
    int k = 0;
    for (int i = 0; i < n_; ++i) {
      for (const TransitionId& id : uavs_[static_cast<size_t>(i)]->batch)
        union_groups_[static_cast<size_t>(k++)] = store_->Next(id.group);
    }
    for (int b = 0; b < batch_; ++b)
      union_groups_[static_cast<size_t>(k++)] = store_->Next(int_batch_[static_cast<size_t>(b)]);
    const int union_count = k;
    // b. target values per UAV network, then the target mixer's weights on S'.
    RunTasks(n_, [&](int j) { UnionTargets(j, union_count, true); });
    // The target mixer's weights on S', one task per batch of columns, each with its own
    // copy of the target mixer (a network's buffers serve one task at a time).
    RunTasks(n_ + 1, [&](int set) {
      const int offset = set * batch_;
      EncodeStates(union_groups_.data() + offset, batch_, su_, offset);
      const auto w =
          target_copies_[static_cast<size_t>(set)]->ComputeWeights(su_.middleCols(offset, batch_));
      for (int c = 0; c < batch_; ++c) {
        float v = 0;
        for (int j = 0; j < n_; ++j)
          v += w(j, c) * uavs_[static_cast<size_t>(j)]->union_tmax[static_cast<size_t>(offset + c)];
        v_int_[static_cast<size_t>(offset + c)] = v;
      }
    });
    // c. the primary updates beside the intermediate update.
    const double lambda = LambdaAt(cfg_, step - 1);
    double int_loss = 0;
    if (cfg_.intermediate_trains_primary) {
      int_loss = IntermediateUpdate(step, union_count, /*into_primaries=*/true);
      RunTasks(n_, [&](int i) { UpdatePrimary(i, lambda, step, /*add_intermediate=*/true); });
    } else {
      RunTasks(n_ + 1, [&](int t) {
        if (t < n_) {
          UpdatePrimary(t, lambda, step);
        } else {
          int_loss = IntermediateUpdate(step, union_count, false);
        }
      });
    }
    TrainStats s;
    s.primary_loss = MeanPrimaryLoss();
    s.intermediate_loss = int_loss;
    return s;
  }

  // The intermediate network's update on the joint batch:
  //   y_int = R + γ(1-d) Σ_j w_j^t(S') max_a Q_j^t(s'_j, a),  Q_int = Σ_j w_j(S) Q_j(s_j, a_j).
  double IntermediateUpdate(long long step, int union_count, bool into_primaries) {
    const TransitionStore& store = *store_;
    const int offset = union_count - batch_;
    EncodeStates(int_batch_.data(), batch_, s_);
    for (int j = 0; j < n_; ++j) {
      for (int b = 0; b < batch_; ++b)
        qs_(j, b) = uavs_[static_cast<size_t>(j)]->int_q[static_cast<size_t>(b)];
    }
    const auto qint = mixer_.online->Forward(qs_, s_.leftCols(batch_));
    int_pred_.resize(static_cast<size_t>(batch_));
    int_target_.resize(static_cast<size_t>(batch_));
    int_grad_.resize(static_cast<size_t>(batch_));
    const auto gamma = static_cast<float>(cfg_.gamma);
    for (int b = 0; b < batch_; ++b) {
      const int64_t g = int_batch_[static_cast<size_t>(b)];
      const float done = store.Terminal(g) ? 1.0f : 0.0f;
      int_target_[static_cast<size_t>(b)] =
          store.JointReward(g) + gamma * (1 - done) * v_int_[static_cast<size_t>(offset + b)];
      int_pred_[static_cast<size_t>(b)] = qint(0, b);
    }
    const double loss = nn::ComputeLoss(loss_, int_pred_, int_target_, int_grad_);
    CheckFinite(loss, "intermediate network", step);
    dqtot_ = Eigen::Map<const Matrix>(int_grad_.data(), 1, batch_);
    mixer_.store->ZeroGrad();
    const auto dqs = mixer_.online->Backward(dqtot_);
    mixer_.adam->Step();
    if (into_primaries) dqs_copy_ = dqs;  // sent into the agents by UpdatePrimary
    return loss;
  }

  // QMIX/VDN: sends dQ_tot/dq_j back through each agent network (its forward on the joint
  // batch, from UnionTargets, is still in its buffers) and steps its optimiser.
  void BackpropIntoAgents(const nn::ConstMatrixRef& dqs) {
    const TransitionStore& store = *store_;
    dqs_copy_ = dqs;
    RunTasks(n_, [&](int j) {
      Uav& u = *uavs_[static_cast<size_t>(j)];
      u.int_dq.setZero();
      for (int b = 0; b < batch_; ++b) {
        const int64_t g = int_batch_[static_cast<size_t>(b)];
        if (store.Alive(g, j)) u.int_dq(store.Action(g, j), b) = dqs_copy_(j, b);
      }
      u.net->online_store->ZeroGrad();
      u.net->online.Backward(u.int_dq);
      u.net->adam.Step();
    });
  }

  double MeanPrimaryLoss() const {
    double sum = 0;
    for (const auto& u : uavs_) sum += u->loss;
    return sum / n_;
  }

  // ---- MADQN ----
  TrainStats MadqnStep(long long step) {
    RunTasks(n_, [&](int i) {
      SamplePrimary(i, env_);
      UpdatePrimary(i, 0.0, step);
    });
    TrainStats s;
    s.primary_loss = MeanPrimaryLoss();
    s.intermediate_loss = std::numeric_limits<double>::quiet_NaN();
    return s;
  }

  // ---- QMIX / VDN: the joint TD loss on Q_tot, end to end ----
  TrainStats JointStep(long long step) {
    const TransitionStore& store = *store_;
    SampleJoint();
    for (int b = 0; b < batch_; ++b)
      union_groups_[static_cast<size_t>(b)] = store.Next(int_batch_[static_cast<size_t>(b)]);
    // Per agent: target max on s'_j and the online forward on s_j, kept for backward.
    RunTasks(n_, [&](int j) { UnionTargets(j, batch_, true); });
    for (int j = 0; j < n_; ++j) {
      for (int b = 0; b < batch_; ++b) {
        qs_(j, b) = uavs_[static_cast<size_t>(j)]->int_q[static_cast<size_t>(b)];
        tq_(j, b) = uavs_[static_cast<size_t>(j)]->union_tmax[static_cast<size_t>(b)];
      }
    }
    EncodeStates(union_groups_.data(), batch_, su_);
    const auto qtot_t = mixer_.target->Forward(tq_, su_.leftCols(batch_));
    int_target_.resize(static_cast<size_t>(batch_));
    const auto gamma = static_cast<float>(cfg_.gamma);
    for (int b = 0; b < batch_; ++b) {
      const int64_t g = int_batch_[static_cast<size_t>(b)];
      const float done = store.Terminal(g) ? 1.0f : 0.0f;
      int_target_[static_cast<size_t>(b)] =
          store.JointReward(g) + gamma * (1 - done) * qtot_t(0, b);
    }
    EncodeStates(int_batch_.data(), batch_, s_);
    const auto qtot = mixer_.online->Forward(qs_, s_.leftCols(batch_));
    int_pred_.resize(static_cast<size_t>(batch_));
    int_grad_.resize(static_cast<size_t>(batch_));
    for (int b = 0; b < batch_; ++b) int_pred_[static_cast<size_t>(b)] = qtot(0, b);
    const double loss = nn::ComputeLoss(loss_, int_pred_, int_target_, int_grad_);
    CheckFinite(loss, algo_ == Algo::kQmix ? "QMIX joint" : "VDN joint", step);
    dqtot_ = Eigen::Map<const Matrix>(int_grad_.data(), 1, batch_);
    if (mixer_.store->Size() > 0) mixer_.store->ZeroGrad();
    const auto dqs = mixer_.online->Backward(dqtot_);
    if (mixer_.adam) mixer_.adam->Step();
    BackpropIntoAgents(dqs);
    TrainStats s;
    s.primary_loss = loss;
    s.intermediate_loss = std::numeric_limits<double>::quiet_NaN();
    return s;
  }

  // ---- persistence helpers ----
  void AddShapeMetadata(SafetensorsFile& file) const {
    file.metadata["format_version"] = std::string(nn::kParamFormatVersion);
    file.metadata["learner_algo"] = cfg_.algo;
    file.metadata["uavs"] = std::to_string(n_);
    file.metadata["rows"] = std::to_string(rows_);
    file.metadata["cols"] = std::to_string(cols_);
  }

  void CheckShapeMetadata(const SafetensorsFile& file, const std::string& path) const {
    auto check = [&](const char* key, const std::string& want) {
      const std::string got = Meta(file, key, path);
      if (got != want) {
        ThrowInput("{}: the file has {} = {}, this learner needs {}", path, key, got, want);
      }
    };
    check("format_version", std::string(nn::kParamFormatVersion));
    check("learner_algo", cfg_.algo);
    check("uavs", std::to_string(n_));
    check("rows", std::to_string(rows_));
    check("cols", std::to_string(cols_));
  }

  static std::string Meta(const SafetensorsFile& file, const std::string& key,
                          const std::string& path) {
    auto it = file.metadata.find(key);
    if (it == file.metadata.end()) ThrowInput("{}: metadata key '{}' is missing", path, key);
    return it->second;
  }

  static std::string RngString(const Rng& rng) {
    const auto s = rng.State();
    return fmt::format("{:016x}{:016x}{:016x}{:016x}", s[0], s[1], s[2], s[3]);
  }

  static std::array<uint64_t, 4> ParseRng(const std::string& text, const std::string& path) {
    if (text.size() != 64) ThrowInput("{}: malformed RNG state '{}'", path, text);
    std::array<uint64_t, 4> s{};
    for (size_t k = 0; k < 4; ++k) s[k] = std::stoull(text.substr(16 * k, 16), nullptr, 16);
    return s;
  }

  static void AppendAdam(const nn::Adam& adam, const std::string& prefix, SafetensorsFile& file) {
    const auto& m = adam.FirstMoment();
    const auto& v = adam.SecondMoment();
    file.tensors[prefix + "m"] = SafetensorsTensor::FromF32(
        {m.size()}, std::span<const float>(m.data(), static_cast<size_t>(m.size())));
    file.tensors[prefix + "v"] = SafetensorsTensor::FromF32(
        {v.size()}, std::span<const float>(v.data(), static_cast<size_t>(v.size())));
    file.metadata[prefix + "step"] = std::to_string(adam.StepCount());
  }

  static void LoadAdam(const SafetensorsFile& file, const std::string& prefix,
                       const std::string& path, nn::Adam& adam) {
    auto get = [&](const std::string& name) {
      auto it = file.tensors.find(name);
      if (it == file.tensors.end() || it->second.dtype != DType::kF32 ||
          it->second.NumElements() != adam.FirstMoment().size()) {
        ThrowInput("{}: optimiser tensor '{}' is missing or has the wrong size", path, name);
      }
      const std::vector<float> values = it->second.ToF32();
      return nn::Vector(
          Eigen::Map<const nn::Vector>(values.data(), static_cast<Eigen::Index>(values.size())));
    };
    const nn::Vector m = get(prefix + "m");
    const nn::Vector v = get(prefix + "v");
    adam.SetState(std::stoll(Meta(file, prefix + "step", path)), m, v);
  }

  LearnerConfig cfg_;
  replay::ReplayConfig rcfg_;
  Algo algo_;
  int n_;
  int rows_;
  int cols_;
  int in_;
  int state_size_;
  int batch_;
  int union_cols_;
  ThreadPool pool_;
  std::vector<std::exception_ptr> task_errors_;  // per task of the current RunTasks
  Rng int_rng_;
  nn::TdLoss loss_;
  std::vector<std::unique_ptr<Uav>> uavs_;
  std::vector<std::unique_ptr<replay::Sampler>> samplers_;
  const TransitionStore* sampler_store_ = nullptr;  // the store the samplers read
  MixerBundle mixer_;
  // Copies of the SERT target mixer, one per column set of the union (phase b).
  std::vector<std::unique_ptr<nn::ParamStore>> copy_stores_;
  std::vector<std::unique_ptr<nn::SertMixer>> target_copies_;
  const TransitionStore* store_ = nullptr;
  const Env* env_ = nullptr;
  long long train_steps_ = 0;
  Matrix act_x_;
  std::vector<int64_t> int_batch_;
  std::vector<int64_t> union_groups_;
  Matrix s_;   // [S, B] joint-batch states
  Matrix su_;  // [S, (N+1)B] union next states
  Matrix qs_;  // [N, B]
  Matrix tq_;  // [N, B]
  Matrix dqtot_;
  Matrix dqs_copy_;
  std::vector<float> v_int_;
  float v_scale_ = 1.0f;  // 1 (joint) or 1/N (per_uav) on v_int in the primary target
  std::vector<float> int_pred_, int_target_, int_grad_;
};

}  // namespace

std::unique_ptr<Learner> MakeMultiAgentDqn(const LearnerConfig& cfg,
                                           const replay::ReplayConfig& rcfg,
                                           const world::World& world, uint64_t seed, int threads) {
  return std::make_unique<MultiAgentDqn>(cfg, rcfg, world, seed, threads);
}

std::unique_ptr<Learner> MakeLearner(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg,
                                     const world::World& world, uint64_t seed, int threads) {
  return MakeMultiAgentDqn(cfg, rcfg, world, seed, threads);
}

}  // namespace sert::agents
