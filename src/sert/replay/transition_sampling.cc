// Uniform draws from the compact replay store (transition_store.h; paper §4.4: the shared
// buffer D_shared and each UAV's own transitions; DESIGN.md §4): groups, any UAV's transition
// and one UAV's own over the ring of agent experience, and the same over the pinned
// demonstration prefix (DQfD). Each draw rejects what is not a transition (final groups, the
// newest group, failed UAVs) and stays uniform over what is; where rejection keeps failing
// (almost every stored UAV failed) an exact count-and-pick takes over.
#include "sert/core/error.h"
#include "sert/replay/transition_store.h"

namespace sert::replay {

namespace {
constexpr int kMaxRejections = 1024;  // then an exact scan (keeps draws uniform)
}  // namespace

int64_t TransitionStore::SampleGroup(Rng& rng) const {
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_);
  for (;;) {
    const int64_t g = pinned_ + rng.UniformInt(n);
    if (IsTransitionGroup(g)) return g;
  }
}

int64_t TransitionStore::SampleDemoGroup(Rng& rng) const {
  SERT_CHECK(demo_groups_ > 0);
  const auto n = static_cast<uint32_t>(pinned_);
  for (;;) {
    const int64_t g = rng.UniformInt(n);
    if (IsTransitionGroup(g)) return g;
  }
}

TransitionId TransitionStore::SampleDemo(Rng& rng) const {
  SERT_CHECK(demo_groups_ > 0);
  const auto n = static_cast<uint32_t>(pinned_ * uavs_);
  for (;;) {  // planner episodes: a UAV fails only where the scenario schedules it
    const uint32_t k = rng.UniformInt(n);
    const int64_t g = k / static_cast<uint32_t>(uavs_);
    const int u = static_cast<int>(k % static_cast<uint32_t>(uavs_));
    if (IsTransitionGroup(g) && Alive(g, u)) return {g, u};
  }
}

TransitionId TransitionStore::SampleShared(Rng& rng) const {
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_ * uavs_);
  for (int tries = 0; tries < kMaxRejections; ++tries) {
    const uint32_t k = rng.UniformInt(n);
    const int64_t g = pinned_ + k / static_cast<uint32_t>(uavs_);
    const int u = static_cast<int>(k % static_cast<uint32_t>(uavs_));
    if (IsTransitionGroup(g) && Alive(g, u)) return {g, u};
  }
  // Rare (almost every stored UAV failed): an exact draw over the valid ones.
  int64_t count = 0;
  for (int64_t g = pinned_; g < pinned_ + written_; ++g) {
    if (!IsTransitionGroup(g)) continue;
    for (int u = 0; u < uavs_; ++u) count += Alive(g, u) ? 1 : 0;
  }
  SERT_CHECK(count > 0);
  int64_t pick = rng.UniformInt(static_cast<uint32_t>(count));
  for (int64_t g = pinned_; g < pinned_ + written_; ++g) {
    if (!IsTransitionGroup(g)) continue;
    for (int u = 0; u < uavs_; ++u) {
      if (Alive(g, u) && pick-- == 0) return {g, u};
    }
  }
  SERT_CHECK(false);
  return {};
}

bool TransitionStore::TrySampleOwn(int uav, Rng& rng, TransitionId& out) const {
  SERT_CHECK(uav >= 0 && uav < uavs_);
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_);
  for (int tries = 0; tries < kMaxRejections; ++tries) {
    const int64_t g = pinned_ + rng.UniformInt(n);
    if (IsTransitionGroup(g) && Alive(g, uav)) {
      out = {g, uav};
      return true;
    }
  }
  // Rare (the UAV was failed or grounded in almost every stored step): an exact draw.
  int64_t count = 0;
  const int64_t end = pinned_ + written_;
  for (int64_t g = pinned_; g < end; ++g) count += IsTransitionGroup(g) && Alive(g, uav) ? 1 : 0;
  if (count == 0) return false;
  int64_t pick = rng.UniformInt(static_cast<uint32_t>(count));
  for (int64_t g = pinned_; g < end; ++g) {
    if (IsTransitionGroup(g) && Alive(g, uav) && pick-- == 0) {
      out = {g, uav};
      return true;
    }
  }
  SERT_CHECK(false);
  return false;
}

TransitionId TransitionStore::SampleOwn(int uav, Rng& rng) const {
  TransitionId id;
  SERT_CHECK(TrySampleOwn(uav, rng, id));
  return id;
}

}  // namespace sert::replay
