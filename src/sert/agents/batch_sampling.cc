// The batches of one training step (see batch_sampling.h).
#include "sert/agents/batch_sampling.h"

#include <algorithm>
#include <cmath>

#include "sert/core/error.h"
#include "sert/world/observation.h"

namespace sert::agents {

using replay::TransitionId;
using replay::TransitionStore;

BatchSampler::BatchSampler(const LearnerConfig& cfg, const replay::ReplayConfig& rcfg, int uavs,
                           int networks, int batch, world::ObsKind kind, uint64_t seed)
    : cfg_(cfg),
      rcfg_(rcfg),
      rchoices_(replay::ParseChoices(rcfg)),
      uavs_(uavs),
      networks_(networks),
      batch_(batch),
      kind_(kind),
      cut_off_label_(ParseChoices(cfg).CutsOffLabel()),
      joint_rng_(DeriveSeed(seed, 99)) {
  for (int i = 0; i < uavs; ++i)
    uav_rng_.emplace_back(DeriveSeed(seed, 100 + static_cast<uint64_t>(i)));
  current_.resize(static_cast<size_t>(uavs));
  served_.resize(static_cast<size_t>(uavs));
  probability_.resize(static_cast<size_t>(batch));
}

void BatchSampler::Attach(PrimaryNetworks& nets, std::vector<NetBatch>& batches) {
  nets_ = &nets;
  batches_ = &batches;
}

void BatchSampler::Bind(const TransitionStore& store) {
  if (store_ == &store && !samplers_.empty()) return;
  // The samplers (and priorities) hold a reference to their store: rebuild them for another.
  samplers_.clear();
  for (int i = 0; i < uavs_; ++i)
    samplers_.push_back(std::make_unique<replay::Sampler>(rcfg_, store));
  priorities_.clear();
  if (rchoices_.KeepsPriorities()) {
    for (int k = 0; k < networks_; ++k) {
      priorities_.push_back(
          std::make_unique<replay::Priorities>(store, rcfg_.priority_alpha, rcfg_.priority_eps));
    }
  }
  for (auto& c : current_) c.resize(static_cast<size_t>(store.local_size()));
  store_ = &store;
}

void BatchSampler::FillNStep(Sample& s) const {
  s.nstep = store_->NStep(s.id.group, s.id.uav, cfg_.n_step, static_cast<float>(cfg_.gamma),
                          cut_off_label_);
}

void BatchSampler::SamplePrimary(int k, PrimaryNetworks& nets, std::vector<NetBatch>& batches,
                                 const world::Env* env, bool demo_only) {
  const TransitionStore& store = *store_;
  NetBatch& b = batches[static_cast<size_t>(k)];
  b.samples.resize(static_cast<size_t>(batch_));
  if (!priorities_.empty()) priorities_[static_cast<size_t>(k)]->Sync();
  SERT_CHECK(nets_ == &nets && batches_ == &batches);
  const bool prioritized = rchoices_.sampler == replay::SamplerKind::kPrioritized;
  const bool has_demos = store.num_demo_groups() > 0;
  // The UAVs this network draws for, each with its share of the slots: those that fly this
  // episode (a UAV grounded by fleet.fly_min is not in the fleet; it may never have flown).
  const int first = nets.FirstServed(k);
  int served = 0;
  for (int s = 0; s < nets.NumServed(); ++s) {
    if (env == nullptr || !env->grounded(first + s))
      served_[static_cast<size_t>(served++)] = first + s;
  }
  SERT_CHECK(served > 0);
  bool any_weighted = false;
  for (int s = 0; s < served; ++s) {
    const int uav = served_[static_cast<size_t>(s)];
    const int lo = batch_ * s / served, hi = batch_ * (s + 1) / served;
    const int len = hi - lo;
    Rng& rng = uav_rng_[static_cast<size_t>(uav)];
    const int demos = !has_demos  ? 0
                      : demo_only ? len
                                  : static_cast<int>(std::lround(cfg_.demo_fraction * len));
    for (int j = 0; j < demos; ++j) {
      Sample& x = b.samples[static_cast<size_t>(lo + j)];
      x.id = store.SampleDemo(rng);
      x.demo = true;
      x.weight = 1.0f;
    }
    const int rest = len - demos;
    if (rest == 0) continue;
    SERT_CHECK(!demo_only);
    if (prioritized) {
      for (int j = 0; j < rest; ++j) {
        Sample& x = b.samples[static_cast<size_t>(lo + demos + j)];
        x.id = priorities_[static_cast<size_t>(k)]->Sample(
            rng, &probability_[static_cast<size_t>(lo + demos + j)]);
        x.demo = false;
      }
      any_weighted = true;
      continue;
    }
    const float* current = nullptr;
    if (rchoices_.sampler == replay::SamplerKind::kSimilarity) {
      // UAV i's current local state s_i (paper §4.4), as it would observe it now.
      world::LocalScratch scratch;
      world::EncodeLocal(world::MakeLocalView(*env, uav, kind_, scratch, store.frame()),
                         current_[static_cast<size_t>(uav)].data());
      current = current_[static_cast<size_t>(uav)].data();
    }
    b.ids.resize(static_cast<size_t>(rest));
    samplers_[static_cast<size_t>(uav)]->SampleBatch(uav, current, this, rng, b.ids);
    for (int j = 0; j < rest; ++j) {
      Sample& x = b.samples[static_cast<size_t>(lo + demos + j)];
      x.id = b.ids[static_cast<size_t>(j)];
      x.demo = false;
      x.weight = 1.0f;
    }
  }
  if (any_weighted) {
    // Importance weights (M · P)^−β, normalised by the batch's largest.
    const double frac = std::min(
        1.0, static_cast<double>(train_steps_) / static_cast<double>(rcfg_.priority_beta_steps));
    const double beta = rcfg_.priority_beta_start + (1.0 - rcfg_.priority_beta_start) * frac;
    const replay::Priorities& pri = *priorities_[static_cast<size_t>(k)];
    double max_w = 0;
    for (int j = 0; j < batch_; ++j) {
      const Sample& x = b.samples[static_cast<size_t>(j)];
      if (!x.demo) max_w = std::max(max_w, pri.Weight(probability_[static_cast<size_t>(j)], beta));
    }
    for (int j = 0; j < batch_; ++j) {
      Sample& x = b.samples[static_cast<size_t>(j)];
      if (!x.demo) {
        x.weight =
            static_cast<float>(pri.Weight(probability_[static_cast<size_t>(j)], beta) / max_w);
      }
    }
  }
  for (Sample& x : b.samples) FillNStep(x);
}

void BatchSampler::SampleJoint(std::span<Sample> joint, bool demo_only) {
  const TransitionStore& store = *store_;
  const int len = static_cast<int>(joint.size());
  const bool has_demos = store.num_demo_groups() > 0;
  const int demos = !has_demos  ? 0
                    : demo_only ? len
                                : static_cast<int>(std::lround(cfg_.demo_fraction * len));
  const auto gamma = static_cast<float>(cfg_.gamma);
  for (int b = 0; b < len; ++b) {
    Sample& x = joint[static_cast<size_t>(b)];
    x.demo = b < demos;
    x.id = {x.demo ? store.SampleDemoGroup(joint_rng_) : store.SampleGroup(joint_rng_), 0};
    x.weight = 1.0f;
    x.nstep = store.NStepJoint(x.id.group, cfg_.JointNStep(), gamma, cut_off_label_);
  }
}

void BatchSampler::AfterUpdate(int k, const NetBatch& b) {
  if (priorities_.empty()) return;
  replay::Priorities& pri = *priorities_[static_cast<size_t>(k)];
  for (size_t j = 0; j < b.samples.size(); ++j) {
    if (!b.samples[j].demo) pri.Update(b.samples[j].id, b.abs_td[j]);
  }
}

// TdErrorFn for the similarity sampler: |r + γ(1-d) max_a Q_i^t(s', a) − Q_i(s, a)| with the
// network of UAV `uav` (paper §4.4), on transitions of any UAV; or, with similarity_td =
// "stored", the |δ| of each transition's last update.
void BatchSampler::AbsTdErrors(int uav, std::span<const TransitionId> ids, std::span<float> out) {
  const int k = nets_->NetOf(uav);
  if (rchoices_.similarity_td == replay::SimilarityTd::kStored) {
    const replay::Priorities& pri = *priorities_[static_cast<size_t>(k)];
    for (size_t j = 0; j < ids.size(); ++j) out[j] = pri.AbsTd(ids[j]);
    return;
  }
  const TransitionStore& store = *store_;
  NetBatch& b = (*batches_)[static_cast<size_t>(k)];
  const int cols = static_cast<int>(ids.size());
  for (int c = 0; c < cols; ++c) {
    const TransitionId id = ids[static_cast<size_t>(c)];
    const int64_t next = store.Next(id.group);
    nets_->EncodeStored(store, id.group, id.uav, b.x.col(c).data());
    nets_->EncodeStored(store, next, id.uav, b.xn.col(c).data());
    const uint8_t legal = nets_->Mask(store, next, id.uav);
    for (int a = 0; a < kActions; ++a) b.mask(a, c) = static_cast<uint8_t>(legal >> a & 1);
  }
  nets_->BootstrapValues(k, b, cols, b.tmax);
  const auto q = nets_->net(k).online.Forward(b.x.leftCols(cols));
  const auto gamma = static_cast<float>(cfg_.gamma);
  for (int c = 0; c < cols; ++c) {
    const TransitionId id = ids[static_cast<size_t>(c)];
    const float done = store.Terminal(id.group, id.uav) ? 1.0f : 0.0f;
    const float y =
        store.Reward(id.group, id.uav) + gamma * (1 - done) * b.tmax[static_cast<size_t>(c)];
    out[static_cast<size_t>(c)] = std::abs(y - q(store.Action(id.group, id.uav), c));
  }
}

}  // namespace sert::agents
