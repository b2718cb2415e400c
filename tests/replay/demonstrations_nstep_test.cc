// The replay store's demonstration prefix (Pin, SampleDemo), its n-step returns (NStep,
// NStepJoint) and the window frame's stored encodings (transition_store.h; README
// "Learning").
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "replay_test_util.h"
#include "sert/core/error.h"

namespace sert::replay {
namespace {

using namespace testing;  // NOLINT
using world::Env;

// Plays whole episodes into `store` until `episodes` have ended.
void PlayEpisodes(Env& env, TransitionStore& store, Rng& rng, uint64_t& next_seed, int episodes) {
  int ended = 0;
  env.Reset(next_seed++);
  while (ended < episodes) {
    PlayStep(env, store, rng, next_seed);
    if (env.done()) ++ended;
  }
}

TEST(DemoPrefix, PinnedEpisodesSurviveTheRingAndAreDrawnApart) {
  auto world = MakeTestWorld(3, 3, 2);
  Env env(world);
  TransitionStore store(3, 3, 2, 2 * 300, world::ObsKind::kLocal);
  Rng rng(1);
  uint64_t seed = 10;
  PlayEpisodes(env, store, rng, seed, 4);
  const int64_t pinned = store.num_transition_groups() + 4;  // plus one final group each
  store.Pin();
  EXPECT_EQ(store.pinned_groups(), pinned);
  EXPECT_EQ(store.num_demo_groups(), pinned - 4);
  EXPECT_EQ(store.num_transition_groups(), 0);
  std::vector<uint8_t> demo_bytes;
  store.Save(demo_bytes);
  // Fill the ring several times over.
  env.Reset(seed++);
  for (int t = 0; t < 2000; ++t) PlayStep(env, store, rng, seed);
  EXPECT_GT(store.num_transition_groups(), 200);
  Rng draw(3);
  std::set<int64_t> demo_groups;
  for (int k = 0; k < 2000; ++k) {
    const TransitionId d = store.SampleDemo(draw);
    EXPECT_LT(d.group, pinned);
    EXPECT_TRUE(store.IsDemo(d.group));
    EXPECT_TRUE(store.IsTransitionGroup(d.group));
    demo_groups.insert(d.group);
    const TransitionId a = store.SampleShared(draw);
    EXPECT_GE(a.group, pinned);
    EXPECT_FALSE(store.IsDemo(a.group));
    EXPECT_GE(store.SampleGroup(draw), pinned);
    EXPECT_GE(store.SampleOwn(1, draw).group, pinned);
  }
  EXPECT_EQ(static_cast<int64_t>(demo_groups.size()), store.num_demo_groups());
  // The demonstrations' bytes are untouched by the ring.
  TransitionStore fresh(3, 3, 2, 2 * 300, world::ObsKind::kLocal);
  fresh.Load(demo_bytes.data(), demo_bytes.size(), "demo");
  for (int64_t g = 0; g < pinned; ++g) {
    for (int u = 0; u < 2; ++u) {
      EXPECT_EQ(StoredLocal(store, g, u), StoredLocal(fresh, g, u));
      EXPECT_EQ(store.Reward(g, u), fresh.Reward(g, u));
    }
  }
  // Next() stays inside each region.
  EXPECT_EQ(store.Next(pinned - 2), pinned - 1);
  EXPECT_EQ(store.Next(store.capacity_groups() - 1), pinned);
}

TEST(DemoPrefix, SaveLoadKeepsThePrefix) {
  auto world = MakeTestWorld(3, 4, 2);
  Env env(world);
  TransitionStore store(3, 4, 2, 2 * 200, world::ObsKind::kLocal);
  Rng rng(2);
  uint64_t seed = 20;
  PlayEpisodes(env, store, rng, seed, 3);
  store.Pin();
  env.Reset(seed++);
  for (int t = 0; t < 500; ++t) PlayStep(env, store, rng, seed);
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(3, 4, 2, 2 * 200, world::ObsKind::kLocal);
  loaded.Load(saved.data(), saved.size(), "ckpt");
  EXPECT_EQ(loaded.pinned_groups(), store.pinned_groups());
  EXPECT_EQ(loaded.num_demo_groups(), store.num_demo_groups());
  EXPECT_EQ(loaded.groups_committed(), store.groups_committed());
  std::vector<uint8_t> again;
  loaded.Save(again);
  EXPECT_EQ(again, saved);
  Rng a(5), b(5);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(store.SampleDemo(a).group, loaded.SampleDemo(b).group);
    EXPECT_EQ(store.SampleShared(a).group, loaded.SampleShared(b).group);
  }
}

TEST(DemoPrefix, PinRefusesHalfEpisodesLateCallsAndNoRoomLeft) {
  auto world = MakeTestWorld(3, 3, 2);
  Env env(world);
  Rng rng(4);
  uint64_t seed = 30;
  {
    TransitionStore store(3, 3, 2, 2 * 300, world::ObsKind::kLocal);
    env.Reset(seed++);
    PlayStep(env, store, rng, seed);
    if (!env.done()) {
      EXPECT_THROW(store.Pin(), InputError);  // mid-episode
    }
  }
  {
    TransitionStore store(3, 3, 2, 2 * 300, world::ObsKind::kLocal);
    PlayEpisodes(env, store, rng, seed, 1);
    store.Pin();
    EXPECT_THROW(store.Pin(), InputError);  // once
  }
  {
    TransitionStore store(3, 3, 2, 2 * 40, world::ObsKind::kLocal);
    PlayEpisodes(env, store, rng, seed, 1);
    if (store.capacity_groups() - store.num_transition_groups() - 1 < 2) {
      EXPECT_THROW(store.Pin(), InputError);
    }
  }
}

// A hand-checked n-step return: rewards summed with γ^k up to n steps, stopping at the
// episode's last step, bootstrapping from the group after the last step taken.
TEST(NStep, SumsDiscountedRewardsAndStopsAtTheEpisodeEnd) {
  // Short episodes (20 steps), so that many returns are cut short by an episode's end.
  auto world = MakeTestWorld(4, 4, 2, [](world::ScenarioConfig& c) { c.fleet.endurance_s = 200; });
  Env env(world);
  TransitionStore store(4, 4, 2, 2 * 500, world::ObsKind::kLocal);
  Rng rng(6);
  uint64_t seed = 40;
  env.Reset(seed++);
  for (int t = 0; t < 300; ++t) PlayStep(env, store, rng, seed);
  const float gamma = 0.9f;
  int checked_full = 0, checked_cut = 0;
  for (int64_t g = 0; g + 8 < store.capacity_groups() && g < 280; ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    for (int u = 0; u < 2; ++u) {
      for (int n : {1, 3}) {
        const NStepReturn r = store.NStep(g, u, n, gamma);
        float ret = 0, factor = 1;
        int64_t cur = g;
        int steps = 0;
        for (int k = 0; k < n; ++k) {
          ret += factor * store.Reward(cur, u);
          ++steps;
          if (store.Last(cur) || store.Terminal(cur, u) || k + 1 == n ||
              !store.IsTransitionGroup(store.Next(cur)))
            break;
          factor *= gamma;
          cur = store.Next(cur);
        }
        EXPECT_NEAR(r.ret, ret, 1e-6) << g << " " << u << " n " << n;
        EXPECT_EQ(r.steps, steps);
        EXPECT_EQ(r.boot, store.Next(cur));
        EXPECT_FLOAT_EQ(r.discount, std::pow(gamma, static_cast<float>(steps)));
        EXPECT_EQ(r.done, store.Terminal(cur, u));
        if (n == 3) (steps == 3 ? checked_full : checked_cut)++;
      }
      // n = 1 is the one-step transition.
      const NStepReturn one = store.NStep(g, u, 1, gamma);
      EXPECT_EQ(one.ret, store.Reward(g, u));
      EXPECT_EQ(one.boot, store.Next(g));
      EXPECT_EQ(one.discount, gamma);
    }
    const NStepReturn j = store.NStepJoint(g, 1, gamma);
    EXPECT_EQ(j.ret, store.JointReward(g));
    EXPECT_EQ(j.done, store.Terminal(g));
  }
  EXPECT_GT(checked_full, 50);
  EXPECT_GT(checked_cut, 5);  // cut short at episode ends
}

// learner.n_step_cut = "off_label": a return stops before a later step whose move is off its
// label, where a move the planner foresaw finishing as soon counts as on it. UAV 0 is labelled
// at random with random foreseen steps (0 for some moves), UAV 1 never: its returns stay the
// uncut ones, and a joint return stops where UAV 0 goes off its label.
TEST(NStep, OffLabelCutStopsBeforeAMoveOffTheLabel) {
  auto world = MakeTestWorld(4, 4, 2, [](world::ScenarioConfig& c) { c.fleet.endurance_s = 300; });
  Env env(world);
  TransitionStore store(4, 4, 2, 2 * 500, world::ObsKind::kLocal, {}, true);
  Rng rng(12);
  uint64_t seed = 50;
  std::map<int64_t, bool> on_label;  // UAV 0's move of each group, recomputed here
  env.Reset(seed++);
  for (int t = 0; t < 300; ++t) {
    if (env.done()) env.Reset(seed++);
    const int label = static_cast<int>(rng.UniformInt(4));
    std::array<int, 4> extra{};
    for (int m = 0; m < 4; ++m)
      extra[static_cast<size_t>(m)] = m == label ? 0 : static_cast<int>(rng.UniformInt(3)) - 1;
    store.Stage(env, 0);
    store.Label(0, static_cast<world::Move>(label));
    store.LabelSteps(0, extra);
    const world::Move m0 = RandomLegalMove(env, 0, rng);
    env.Choose(0, m0);
    store.Stage(env, 1);
    env.Choose(1, RandomLegalMove(env, 1, rng));
    env.Step();
    store.Commit(env);
    const int flown = static_cast<int>(m0);
    // The step's group: the newest, or the one before the final group an episode's end wrote
    // (no wrap: 300 steps and their final groups fit the 500 groups).
    const int64_t group = store.newest_group() - (env.done() ? 1 : 0);
    on_label[group] = flown == label || extra[static_cast<size_t>(flown)] == 0;
  }
  const float gamma = 0.9f;
  int cut = 0, full = 0, steps_kept = 0;
  for (const auto& [g, on0] : on_label) {
    if (!store.IsTransitionGroup(g)) continue;
    EXPECT_EQ(store.OnLabel(g, 0), on0) << g;
    EXPECT_TRUE(store.OnLabel(g, 1)) << g;  // no label: nothing to be off
    const NStepReturn plain = store.NStep(g, 0, 4, gamma);
    // The reference: the uncut return's steps, up to the first later step off its label.
    int steps = 1;
    int64_t cur = g;
    while (steps < plain.steps && on_label.at(store.Next(cur))) {
      cur = store.Next(cur);
      ++steps;
    }
    float ret = 0, factor = 1;
    for (int64_t h = g, k = 0; k < steps; ++k, h = store.Next(h)) {
      ret += factor * store.Reward(h, 0);
      factor *= gamma;
    }
    const NStepReturn r = store.NStep(g, 0, 4, gamma, true);
    EXPECT_EQ(r.steps, steps) << g;
    EXPECT_NEAR(r.ret, ret, 1e-5) << g;
    EXPECT_EQ(r.boot, store.Next(cur)) << g;
    EXPECT_FLOAT_EQ(r.discount, factor) << g;
    EXPECT_EQ(r.done, store.Terminal(cur, 0)) << g;
    (steps < plain.steps ? cut : full)++;
    if (steps > 1) ++steps_kept;
    // UAV 1 has no labels: the cut changes nothing.
    const NStepReturn p1 = store.NStep(g, 1, 4, gamma), c1 = store.NStep(g, 1, 4, gamma, true);
    EXPECT_EQ(c1.steps, p1.steps) << g;
    EXPECT_EQ(c1.ret, p1.ret) << g;
    EXPECT_EQ(c1.boot, p1.boot) << g;
    // The joint return stops where UAV 0 does (UAV 1 is never off its label).
    const NStepReturn pj = store.NStepJoint(g, 4, gamma);
    const NStepReturn cj = store.NStepJoint(g, 4, gamma, true);
    int jsteps = 1;
    for (int64_t h = g; jsteps < pj.steps && on_label.at(store.Next(h)); h = store.Next(h))
      ++jsteps;
    EXPECT_EQ(cj.steps, jsteps) << g;
    EXPECT_LE(cj.steps, pj.steps) << g;
  }
  EXPECT_GT(cut, 30);
  EXPECT_GT(full, 30);
  EXPECT_GT(steps_kept, 30);  // the cut keeps the on-label steps after the first
}

TEST(WindowSnapshots, StoredEncodingsEqualTheLiveWindowObservation) {
  const world::ObsSpec spec{world::ObsFrame::kWindow, 2, 2, 2};
  auto world = MakeTestWorld(6, 5, 3, [](world::ScenarioConfig& c) { c.map.obstacles = 3; });
  Env env(world);
  env.Reset(5);
  TransitionStore store(6, 5, 3, 30'000, world::ObsKind::kLocal, spec);
  ASSERT_EQ(store.local_size(), world::LocalObsSize(6, 5, spec));
  Rng rng(6);
  uint64_t next_seed = 6;
  int64_t group = 0;
  int checked = 0;
  for (int t = 0; t < 300; ++t) {
    if (env.done()) env.Reset(next_seed++);
    std::vector<std::vector<float>> live(3);
    for (int i = 0; i < 3; ++i) {
      if (!env.alive(i)) continue;
      world::LocalScratch scratch;
      const auto v = world::MakeLocalView(env, i, world::ObsKind::kLocal, scratch, spec);
      live[static_cast<size_t>(i)].resize(static_cast<size_t>(store.local_size()));
      world::EncodeLocal(v, live[static_cast<size_t>(i)].data());
      store.Stage(env, i);
      env.Choose(i, RandomLegalMove(env, i, rng));
    }
    env.Step();
    store.Commit(env);
    for (int i = 0; i < 3; ++i) {
      if (live[static_cast<size_t>(i)].empty()) continue;
      EXPECT_EQ(StoredLocal(store, group, i), live[static_cast<size_t>(i)]) << "step " << t;
      ++checked;
    }
    group = (group + (env.done() ? 2 : 1)) % store.capacity_groups();
  }
  EXPECT_GT(checked, 700);
}

}  // namespace
}  // namespace sert::replay
