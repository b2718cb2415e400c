// The primary-network batch samplers of sampler.h (DESIGN.md §4; paper §4.4, §5.2).
#include "sert/replay/sampler.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Core>

#include "sert/core/error.h"

namespace sert::replay {

namespace {

float Dot(const float* a, const float* b, int n) {
  // Eigen's vectorised reduction: a fixed order for a given build, so results are deterministic.
  return Eigen::Map<const Eigen::VectorXf>(a, n).dot(Eigen::Map<const Eigen::VectorXf>(b, n));
}

// Cosine similarity; 0 when either vector is zero (or the result is not finite). Every term is
// the same Dot, so a state identical to `a` scores exactly 1.
float Cosine(const float* a, double norm2_a, const float* b, int n) {
  const double dot = Dot(a, b, n);
  const double norm2_b = Dot(b, b, n);
  if (!(norm2_a > 0 && norm2_b > 0)) return 0.0f;
  const double cosine = dot / std::sqrt(norm2_a * norm2_b);
  return std::isfinite(cosine) ? static_cast<float>(cosine) : 0.0f;  // keeps the sort's order
}

}  // namespace

ReplayChoices ParseChoices(const ReplayConfig& cfg) {
  ReplayChoices c;
  c.sampler = config::ParseChoice<SamplerKind>(kSamplerNames, "replay.sampler", cfg.sampler);
  c.similarity_td = config::ParseChoice<SimilarityTd>(kSimilarityTdNames, "replay.similarity_td",
                                                      cfg.similarity_td);
  return c;
}

TierSizes ComputeTierSizes(const ReplayConfig& cfg, int pool) {
  SERT_CHECK(pool >= 1);
  TierSizes t;
  t.similar = static_cast<int>(std::lround(cfg.similar_fraction * pool));
  t.similar = std::clamp(t.similar, 1, pool);
  t.less_similar = static_cast<int>(std::lround(cfg.less_similar_fraction * pool));
  t.less_similar = std::clamp(t.less_similar, 0, pool - t.similar);
  t.non_similar = pool - t.similar - t.less_similar;
  return t;
}

Sampler::Sampler(const ReplayConfig& cfg, const TransitionStore& store)
    : cfg_(cfg), kind_(ParseChoices(cfg).sampler), store_(store) {
  if (cfg_.candidates < 1) {
    ThrowInput("config error: replay.candidates = {} must be at least 1", cfg_.candidates);
  }
  if (!(cfg_.similar_fraction > 0 && cfg_.less_similar_fraction >= 0 &&
        cfg_.similar_fraction + cfg_.less_similar_fraction <= 1 + 1e-9)) {
    ThrowInput(
        "config error: replay.similar_fraction = {} and replay.less_similar_fraction = {} "
        "must be positive and sum to at most 1",
        cfg_.similar_fraction, cfg_.less_similar_fraction);
  }
  if (!(cfg_.p_similar >= 0 && cfg_.p_less_similar >= 0 &&
        cfg_.p_similar + cfg_.p_less_similar <= 1 + 1e-9)) {
    ThrowInput(
        "config error: replay.p_similar = {} and replay.p_less_similar = {} must be "
        "non-negative and sum to at most 1",
        cfg_.p_similar, cfg_.p_less_similar);
  }
}

TransitionId Sampler::OwnOrShared(int uav, Rng& rng) const {
  TransitionId id;
  return store_.TrySampleOwn(uav, rng, id) ? id : store_.SampleShared(rng);
}

void Sampler::SampleBatch(int uav, const float* current_state, TdErrorFn* td, Rng& rng,
                          std::span<TransitionId> batch) {
  SERT_CHECK(uav >= 0 && uav < store_.uavs());
  if (kind_ == SamplerKind::kIndependent) {
    for (TransitionId& id : batch) id = OwnOrShared(uav, rng);
    return;
  }
  if (kind_ == SamplerKind::kSharedUniform) {
    for (TransitionId& id : batch) id = store_.SampleShared(rng);
    return;
  }
  SERT_CHECK(kind_ == SamplerKind::kSimilarity);  // prioritized draws come from Priorities
  SERT_CHECK(current_state != nullptr && td != nullptr);

  // Buffers sized once; later calls with the same batch size allocate nothing.
  const int pool = cfg_.candidates;
  const auto slots = batch.size();
  const int size = store_.local_size();
  if (pool_.capacity() < static_cast<size_t>(pool)) {
    pool_.reserve(static_cast<size_t>(pool));
    similarity_.reserve(static_cast<size_t>(pool));
    order_.reserve(static_cast<size_t>(pool));
    pool_scratch_.reserve(static_cast<size_t>(pool));
    sim_scratch_.reserve(static_cast<size_t>(pool));
  }
  if (candidates_.capacity() < 3 * slots) {
    candidates_.reserve(3 * slots);
    td_.reserve(3 * slots);
    tier_choice_.reserve(slots);
    kept_from_.reserve(slots);
  }
  encoded_.resize(static_cast<size_t>(size));

  // 1-2. The candidate pool, scored by cosine similarity to the current state and sorted,
  // most similar first; ties keep the draw order (deterministic).
  const double norm2_current = Dot(current_state, current_state, size);
  pool_scratch_.resize(static_cast<size_t>(pool));
  sim_scratch_.resize(static_cast<size_t>(pool));
  for (size_t k = 0; k < static_cast<size_t>(pool); ++k) {
    const TransitionId id = store_.SampleShared(rng);
    pool_scratch_[k] = id;
    store_.EncodeLocal(id.group, id.uav, encoded_.data());
    sim_scratch_[k] = Cosine(current_state, norm2_current, encoded_.data(), size);
  }
  order_.resize(static_cast<size_t>(pool));
  std::iota(order_.begin(), order_.end(), 0);
  // std::sort with an index tie-break: stable order without stable_sort's buffer allocation.
  std::sort(order_.begin(), order_.end(), [this](int a, int b) {
    const float sa = sim_scratch_[static_cast<size_t>(a)];
    const float sb = sim_scratch_[static_cast<size_t>(b)];
    return sa > sb || (!(sb > sa) && a < b);
  });
  pool_.resize(static_cast<size_t>(pool));
  similarity_.resize(static_cast<size_t>(pool));
  for (size_t k = 0; k < static_cast<size_t>(pool); ++k) {
    pool_[k] = pool_scratch_[static_cast<size_t>(order_[k])];
    similarity_[k] = sim_scratch_[static_cast<size_t>(order_[k])];
  }
  const TierSizes tiers = ComputeTierSizes(cfg_, pool);
  const int less_begin = tiers.similar;
  const int non_begin = tiers.similar + tiers.less_similar;
  auto from_tier = [&](int begin, int count) {
    return pool_[static_cast<size_t>(begin) + rng.UniformInt(static_cast<uint32_t>(count))];
  };

  // 3. Per slot: a tier, then its candidates — [tier, own] for the similar tier,
  // [tier, similar, own] otherwise — all gathered for one batched |TD| evaluation.
  tier_choice_.resize(slots);
  kept_from_.resize(slots);
  candidates_.clear();
  for (size_t s = 0; s < slots; ++s) {
    const double u = rng.Uniform();
    Tier tier = u < cfg_.p_similar                         ? Tier::kSimilar
                : u < cfg_.p_similar + cfg_.p_less_similar ? Tier::kLessSimilar
                                                           : Tier::kNonSimilar;
    if ((tier == Tier::kLessSimilar && tiers.less_similar == 0) ||
        (tier == Tier::kNonSimilar && tiers.non_similar == 0)) {
      tier = Tier::kSimilar;
    }
    tier_choice_[s] = tier;
    switch (tier) {
      case Tier::kSimilar:
        candidates_.push_back(from_tier(0, tiers.similar));
        break;
      case Tier::kLessSimilar:
        candidates_.push_back(from_tier(less_begin, tiers.less_similar));
        candidates_.push_back(from_tier(0, tiers.similar));
        break;
      case Tier::kNonSimilar:
        candidates_.push_back(from_tier(non_begin, tiers.non_similar));
        candidates_.push_back(from_tier(0, tiers.similar));
        break;
      case Tier::kOwn:
        SERT_CHECK(false);
    }
    candidates_.push_back(OwnOrShared(uav, rng));
  }
  td_.resize(candidates_.size());
  td->AbsTdErrors(uav, candidates_, td_);

  // 4. Keep the largest |TD| per slot (the first on ties); a non-similar sample above the
  // threshold is dropped before the comparison.
  size_t k = 0;
  for (size_t s = 0; s < slots; ++s) {
    const Tier tier = tier_choice_[s];
    const size_t count = tier == Tier::kSimilar ? 2 : 3;
    const Tier sources[3] = {tier, count == 2 ? Tier::kOwn : Tier::kSimilar, Tier::kOwn};
    size_t first = 0;
    if (tier == Tier::kNonSimilar && td_[k] > cfg_.non_similar_td_threshold) first = 1;
    size_t best = first;
    for (size_t c = first + 1; c < count; ++c) {
      if (td_[k + c] > td_[k + best]) best = c;
    }
    batch[s] = candidates_[k + best];
    kept_from_[s] = sources[best];
    k += count;
  }
}

}  // namespace sert::replay
