// Batch samplers for the primary Q-networks (DESIGN.md §4; paper §4.4, §5.2 ablations):
//   independent     UAV i draws uniformly from its own transitions;
//   shared_uniform  UAV i draws uniformly from every UAV's transitions;
//   similarity      the similarity-based experience replay of paper §4.4: 100 candidates
//                   drawn uniformly from the shared buffer, scored by cosine similarity of
//                   their state to UAV i's current state, split into the top 10 % (similar),
//                   next 20 % (less similar) and remaining 70 % (non-similar); each batch
//                   slot picks a tier with probability 0.80 / 0.15 / 0.05 and keeps, among
//                   (tier sample, own-buffer sample) for the similar tier, or (tier sample,
//                   similar-tier sample, own sample) otherwise, the one with the largest
//                   |TD error|; a non-similar sample whose |TD| exceeds the threshold is
//                   discarded first.
//   Where UAV i has no transition of its own yet (fleet.fly_min grounds a slot for whole
//   episodes), its own-buffer draws are shared draws.
//   prioritized     proportional prioritized replay with stored priorities (priorities.h;
//                   Schaul et al. 2016), beside the paper's three.
// Parameters (config [replay], see ReplayConfig): candidates = 100, tiers = 0.10/0.20,
// tier probabilities = 0.80/0.15/0.05, non_similar_td_threshold = 1.0; similarity_td =
// "fresh" (|TD| computed with the current networks, paper §4.4) or "stored" (the |δ| kept by
// the prioritized replay's bookkeeping from each transition's last update: no extra forward
// passes).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sert/core/config.h"
#include "sert/core/rng.h"
#include "sert/replay/transition_store.h"

namespace sert::replay {

// The choices of [replay]: strings in the schema (config.toml keeps its text), enums in the
// code, parsed once by ParseChoices (below; as agents/learner_config.h does for [learner]).
// Each table lists the spellings in the order of its enum's values.
enum class SamplerKind { kSimilarity, kSharedUniform, kIndependent, kPrioritized };
inline constexpr std::array<std::string_view, 4> kSamplerNames = {"similarity", "shared_uniform",
                                                                  "independent", "prioritized"};
enum class SimilarityTd { kFresh, kStored };
inline constexpr std::array<std::string_view, 2> kSimilarityTdNames = {"fresh", "stored"};

struct ReplayConfig {
  std::string sampler = "similarity";   // similarity | shared_uniform | independent | prioritized
  int64_t capacity = 1'000'000;         // UAV-transitions (Table 1)
  int candidates = 100;                 // pool drawn from the shared buffer
  double similar_fraction = 0.10;       // top tier
  double less_similar_fraction = 0.20;  // next tier
  double p_similar = 0.80;
  double p_less_similar = 0.15;  // p_non_similar = 1 - the two
  double non_similar_td_threshold = 1.0;
  std::string similarity_td = "fresh";  // fresh | stored
  double priority_alpha = 0.6;
  double priority_beta_start = 0.4;
  int64_t priority_beta_steps = 100000;
  double priority_eps = 0.01;

  template <class V>
  void Visit(V& v) {
    v.Choice("sampler", sampler, "primary replay", kSamplerNames);
    v.Field("capacity", capacity, "replay capacity in UAV-transitions", config::Range{64, 1e9});
    v.Field("candidates", candidates, "similarity pool size", config::Range{10, 100000});
    v.Field("similar_fraction", similar_fraction, "similar tier share of the pool",
            config::Range{0.01, 1});
    v.Field("less_similar_fraction", less_similar_fraction, "less-similar tier share",
            config::Range{0.0, 1});
    v.Field("p_similar", p_similar, "probability of the similar tier", config::Range{0, 1});
    v.Field("p_less_similar", p_less_similar, "probability of the less-similar tier",
            config::Range{0, 1});
    v.Field("non_similar_td_threshold", non_similar_td_threshold,
            "discard non-similar samples with |TD| above this", config::Range{0, 1e9});
    v.Choice("similarity_td", similarity_td,
             "similarity scoring: fresh |TD| (paper) or the stored priorities' |TD|",
             kSimilarityTdNames);
    v.Field("priority_alpha", priority_alpha, "prioritized replay: exponent alpha",
            config::Range{0, 1});
    v.Field("priority_beta_start", priority_beta_start,
            "prioritized replay: importance exponent beta at the start (anneals to 1)",
            config::Range{0, 1});
    v.Field("priority_beta_steps", priority_beta_steps,
            "prioritized replay: training steps over which beta reaches 1", config::Range{1, 1e12});
    v.Field("priority_eps", priority_eps, "prioritized replay: added to |TD|",
            config::Range{1e-9, 1e3});
  }
};

// The choices of a ReplayConfig as enums.
struct ReplayChoices {
  SamplerKind sampler = SamplerKind::kSimilarity;
  SimilarityTd similarity_td = SimilarityTd::kFresh;

  // Whether the learner keeps per-transition |TD| (priorities.h).
  bool KeepsPriorities() const {
    return sampler == SamplerKind::kPrioritized ||
           (sampler == SamplerKind::kSimilarity && similarity_td == SimilarityTd::kStored);
  }
};

// The choices of `cfg`; InputError naming the key and value of a string that is none of them.
ReplayChoices ParseChoices(const ReplayConfig& cfg);

// Computes |TD error| of UAV `uav`'s networks for transitions `ids` (paper §4.4:
// |r + γ max_a' Q_i^t(s', a') − Q_i(s, a)|), writing one value per id.
class TdErrorFn {
 public:
  virtual ~TdErrorFn() = default;
  virtual void AbsTdErrors(int uav, std::span<const TransitionId> ids, std::span<float> out) = 0;
};

// Tier sizes of a pool of `pool` candidates: round(fraction * pool), clamped to the pool, with
// at least one similar candidate; the non-similar tier takes the rest. Where a chosen tier is
// empty (e.g. fractions summing to 1), the slot falls back to the similar tier.
struct TierSizes {
  int similar = 0;
  int less_similar = 0;
  int non_similar = 0;
};
TierSizes ComputeTierSizes(const ReplayConfig& cfg, int pool);

// Which tier each slot of the last similarity batch came from (for tests and statistics).
enum class Tier : uint8_t { kSimilar = 0, kLessSimilar = 1, kNonSimilar = 2, kOwn = 3 };

class Sampler {
 public:
  Sampler(const ReplayConfig& cfg, const TransitionStore& store);

  // Fills `batch` (its size is the batch size) with transitions for UAV `uav`'s primary
  // network. `current_state` is UAV i's current encoded local state (similarity only);
  // `td` computes |TD| (similarity only). Allocation-free after the first call.
  void SampleBatch(int uav, const float* current_state, TdErrorFn* td, Rng& rng,
                   std::span<TransitionId> batch);

  // Statistics of the last similarity batch: the tier chosen for each slot and the tier the
  // kept sample came from.
  const std::vector<Tier>& last_tier_choice() const { return tier_choice_; }
  const std::vector<Tier>& last_kept_from() const { return kept_from_; }
  // The sorted candidate pool of the last similarity batch (most similar first).
  const std::vector<TransitionId>& last_pool() const { return pool_; }
  const std::vector<float>& last_similarities() const { return similarity_; }

 private:
  // UAV `uav`'s own transition, or any UAV's where it has none yet (a slot that
  // fleet.fly_min has not flown so far).
  TransitionId OwnOrShared(int uav, Rng& rng) const;

  ReplayConfig cfg_;
  SamplerKind kind_;  // cfg_.sampler
  const TransitionStore& store_;
  std::vector<TransitionId> pool_;
  std::vector<float> similarity_;
  std::vector<int> order_;
  std::vector<float> encoded_;  // one state
  std::vector<TransitionId> candidates_;
  std::vector<float> td_;
  std::vector<Tier> tier_choice_;
  std::vector<Tier> kept_from_;
  std::vector<TransitionId> pool_scratch_;
  std::vector<float> sim_scratch_;
};

}  // namespace sert::replay
