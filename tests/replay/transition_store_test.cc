// The compact replay store: snapshots reproduce the live encodings exactly, the ring's validity
// rule, uniform draws, failed UAVs, memory per transition, and checkpoints.
#include "sert/replay/transition_store.h"

#include <gtest/gtest.h>
#include <utility>
#include <memory>

#include <malloc.h>

#include <fstream>
#include <map>
#include <set>
#include <string>
#include <unistd.h>

#include "replay_test_util.h"
#include "sert/core/error.h"

namespace sert::replay {
namespace {

using testing::Fill;
using testing::LiveGlobal;
using testing::LiveLocal;
using testing::MakeTestWorld;
using testing::PlayStep;
using testing::RandomLegalMove;
using testing::StoredGlobal;
using testing::StoredLocal;
using world::Env;
using world::ScenarioConfig;

// Comm loss, peers, a UGV range, failures and obstacles: every branch of MakeLocalView.
void FaultyComms(ScenarioConfig& cfg) {
  cfg.map.obstacles = 4;
  cfg.fleet.endurance_s = 400;  // 40 steps: truncated and successful episodes
  cfg.fleet.sense_radius = 2;
  cfg.comms.ugv_range_m = 700;
  cfg.comms.peer_range_m = 450;
  cfg.faults.random_comm_loss_rate = 0.05;
  cfg.faults.random_comm_loss_max_steps = 4;
  cfg.faults.random_failure_rate = 0.01;
}

struct RoundTripCounts {
  int local = 0;
  int global = 0;
  int finals = 0;
  int with_targets = 0;
};

// Plays `steps` random steps; after each commit, every staged snapshot must encode exactly as
// the live observation did at Stage time, and the global state as the live UGV view whenever
// every alive UAV was connected (kLocal only).
RoundTripCounts CheckRoundTrip(world::ObsKind kind, int steps, uint64_t seed) {
  auto world = MakeTestWorld(6, 7, 3, FaultyComms);
  Env env(world);
  env.Reset(seed);
  TransitionStore store(6, 7, 3, 3 * 100'000, kind);
  Rng rng(seed);
  uint64_t next_seed = seed + 1;
  int64_t group = 0;
  RoundTripCounts counts;
  const int n = env.num_uavs();
  for (int t = 0; t < steps; ++t) {
    if (env.done()) env.Reset(next_seed++);
    std::vector<std::vector<float>> live(static_cast<size_t>(n));
    std::vector<uint8_t> masks(static_cast<size_t>(n));
    const std::vector<float> live_global = LiveGlobal(env);
    bool all_connected = true;
    for (int i = 0; i < n; ++i) {
      if (!env.alive(i)) continue;
      all_connected = all_connected && env.connected(i);
      live[static_cast<size_t>(i)] = LiveLocal(env, i, kind);
      masks[static_cast<size_t>(i)] = env.LegalMask(i);
      store.Stage(env, i);
      env.Choose(i, RandomLegalMove(env, i, rng));
    }
    for (int i = 1; i < n; ++i) {
      for (int j = 0; j < i; ++j) counts.with_targets += env.PendingTarget(j).Valid() ? 1 : 0;
    }
    const bool alive_before[3] = {env.alive(0), env.alive(1), env.alive(2)};
    env.Step();
    store.Commit(env);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(store.Alive(group, i), alive_before[i]);
      if (!alive_before[i]) continue;
      EXPECT_EQ(StoredLocal(store, group, i), live[static_cast<size_t>(i)]) << "step " << t;
      EXPECT_EQ(store.LegalMask(group, i), masks[static_cast<size_t>(i)]);
      EXPECT_EQ(store.Action(group, i), static_cast<int>(env.last_step(i).action));
      EXPECT_EQ(store.Reward(group, i), env.last_step(i).reward);
      EXPECT_EQ(store.Terminal(group, i), env.terminal() || !env.alive(i));
      ++counts.local;
    }
    EXPECT_EQ(store.Terminal(group), env.terminal());
    if (kind == world::ObsKind::kLocal && all_connected) {
      EXPECT_EQ(StoredGlobal(store, group), live_global) << "step " << t;
      ++counts.global;
    }
    group = store.Next(group);
    if (env.done()) {
      // The final next-only group is the state after the last step.
      EXPECT_FALSE(store.IsTransitionGroup(group));
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(store.Alive(group, i), env.alive(i));
        if (env.alive(i)) {
          EXPECT_EQ(StoredLocal(store, group, i), LiveLocal(env, i, kind));
        }
      }
      bool connected = true;
      for (int i = 0; i < n; ++i) connected = connected && (!env.alive(i) || env.connected(i));
      if (kind == world::ObsKind::kLocal && connected && env.num_alive() > 0) {
        EXPECT_EQ(StoredGlobal(store, group), LiveGlobal(env));
      }
      ++counts.finals;
      group = store.Next(group);
    }
  }
  return counts;
}

TEST(TransitionStoreTest, LocalSnapshotsEncodeAsTheLiveObservation) {
  const RoundTripCounts c = CheckRoundTrip(world::ObsKind::kLocal, 3000, 11);
  EXPECT_GT(c.local, 5000);
  EXPECT_GT(c.global, 500);
  EXPECT_GT(c.finals, 30);
  EXPECT_GT(c.with_targets, 1000);
}

TEST(TransitionStoreTest, LocalOnlySnapshotsEncodeAsTheLiveObservation) {
  const RoundTripCounts c = CheckRoundTrip(world::ObsKind::kLocalOnly, 3000, 12);
  EXPECT_GT(c.local, 5000);
  EXPECT_GT(c.finals, 30);
}

// The egocentric frame encodes the same snapshots as the live egocentric view.
TEST(TransitionStoreTest, EgocentricSnapshotsEncodeAsTheLiveObservation) {
  auto world = MakeTestWorld(5, 4, 3, [](ScenarioConfig& c) { c.map.obstacles = 2; });
  Env env(world);
  env.Reset(5);
  TransitionStore store(5, 4, 3, 30'000, world::ObsKind::kLocal, world::ObsFrame::kEgocentric);
  ASSERT_EQ(store.local_size(), world::LocalObsSize(5, 4, world::ObsFrame::kEgocentric));
  Rng rng(6);
  uint64_t next_seed = 6;
  int64_t group = 0;
  int checked = 0;
  for (int t = 0; t < 400; ++t) {
    if (env.done()) env.Reset(next_seed++);
    std::vector<std::vector<float>> live(3);
    for (int i = 0; i < 3; ++i) {
      if (!env.alive(i)) continue;
      world::LocalScratch scratch;
      const auto v = world::MakeLocalView(env, i, world::ObsKind::kLocal, scratch,
                                          world::ObsFrame::kEgocentric);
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
  EXPECT_GT(checked, 1000);
}

// A store of the window frame with the idle input keeps each snapshot's idle steps: its
// encodings equal the live ones, idle scalar included, through a checkpoint too; without the
// input the store has one byte less per snapshot.
TEST(TransitionStoreTest, IdleStepsEncodeAsTheLiveObservation) {
  const world::ObsSpec spec{world::ObsFrame::kWindow, 2, 2, 1, true};
  auto world = MakeTestWorld(5, 4, 2, [](ScenarioConfig& c) { c.map.obstacles = 2; });
  Env env(world);
  env.Reset(5);
  TransitionStore store(5, 4, 2, 30'000, world::ObsKind::kLocal, spec);
  ASSERT_EQ(store.local_size(), world::LocalObsSize(5, 4, spec));
  EXPECT_EQ(TransitionStore::BytesPerTransition(5, 4, 2, false, false, true),
            TransitionStore::BytesPerTransition(5, 4, 2) + 1);
  Rng rng(6);
  uint64_t next_seed = 6;
  int64_t group = 0;
  struct Checked {
    int64_t group;
    int uav;
    std::vector<float> live;
  };
  std::vector<Checked> checked;
  int idle = 0;
  for (int t = 0; t < 400; ++t) {
    if (env.done()) env.Reset(next_seed++);
    std::vector<std::vector<float>> live(2);
    for (int i = 0; i < 2; ++i) {
      if (!env.alive(i)) continue;
      world::LocalScratch scratch;
      const auto v = world::MakeLocalView(env, i, world::ObsKind::kLocal, scratch, spec);
      live[static_cast<size_t>(i)].resize(static_cast<size_t>(store.local_size()));
      world::EncodeLocal(v, live[static_cast<size_t>(i)].data());
      idle += env.idle_steps(i) > 0 ? 1 : 0;
      store.Stage(env, i);
      env.Choose(i, RandomLegalMove(env, i, rng));
    }
    env.Step();
    store.Commit(env);
    for (int i = 0; i < 2; ++i) {
      if (live[static_cast<size_t>(i)].empty()) continue;
      EXPECT_EQ(StoredLocal(store, group, i), live[static_cast<size_t>(i)]) << "step " << t;
      checked.push_back({group, i, live[static_cast<size_t>(i)]});
    }
    group = (group + (env.done() ? 2 : 1)) % store.capacity_groups();
  }
  EXPECT_GT(checked.size(), 600u);
  EXPECT_GT(idle, 200);  // random moves retrace covered cells often
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(5, 4, 2, 30'000, world::ObsKind::kLocal, spec);
  loaded.Load(saved.data(), saved.size(), "ckpt/replay.bin");
  for (const Checked& c : checked) EXPECT_EQ(StoredLocal(loaded, c.group, c.uav), c.live);
  // A store without the input does not read this one's records.
  TransitionStore plain(5, 4, 2, 30'000, world::ObsKind::kLocal,
                        world::ObsSpec{world::ObsFrame::kWindow, 2, 2, 1});
  EXPECT_THROW(plain.Load(saved.data(), saved.size(), "ckpt/replay.bin"), InputError);
}

// A sized store (train.grid_sides) holds snapshots of grids of several sizes, each encoding
// as the live window view and summary state of its own grid, through a checkpoint too.
TEST(TransitionStoreTest, ASizedStoreHoldsEachGridOnItsOwn) {
  const world::ObsSpec frame(world::ObsFrame::kWindow, 2, 2, 2);
  const world::StateSpec summary{world::StateKind::kSummary, 4};
  std::vector<std::unique_ptr<Env>> envs;
  for (auto [rows, cols] : {std::pair{5, 4}, std::pair{8, 7}, std::pair{3, 6}}) {
    envs.push_back(std::make_unique<Env>(
        MakeTestWorld(rows, cols, 3, [](ScenarioConfig& c) { c.map.obstacles = 2; })));
  }
  TransitionStore store(8, 7, 3, 30'000, world::ObsKind::kLocal, frame, false, true);
  EXPECT_TRUE(store.sized());
  ASSERT_EQ(store.local_size(), world::LocalObsSize(8, 7, frame));
  Rng rng(6);
  uint64_t next_seed = 6;
  int64_t group = 0;
  int e = 0;
  Env* env = envs[0].get();
  env->Reset(next_seed++);
  std::set<std::pair<int, int>> grids;
  std::vector<std::pair<int64_t, std::vector<float>>> kept;  // (group, UAV 0's encoding)
  const int global_size = world::GlobalObsSize(8, 7, 3, summary);
  for (int t = 0; t < 600; ++t) {
    std::vector<std::vector<float>> live(3);
    std::vector<uint8_t> safe(3);
    std::vector<float> live_global(static_cast<size_t>(global_size));
    world::Pos positions[world::kMaxUavs];
    world::EncodeGlobal(world::MakeGlobalView(*env, positions), live_global.data(), summary);
    bool all_connected = true;
    for (int i = 0; i < 3; ++i) {
      if (!env->alive(i)) continue;
      all_connected = all_connected && env->connected(i);
      world::LocalScratch scratch;
      const auto v = world::MakeLocalView(*env, i, world::ObsKind::kLocal, scratch, frame);
      live[static_cast<size_t>(i)].resize(static_cast<size_t>(store.local_size()));
      world::EncodeLocal(v, live[static_cast<size_t>(i)].data());
      safe[static_cast<size_t>(i)] = world::SafeMoves(v, env->LegalMask(i));
      store.Stage(*env, i);
      env->Choose(i, RandomLegalMove(*env, i, rng));
    }
    env->Step();
    store.Commit(*env);
    for (int i = 0; i < 3; ++i) {
      if (live[static_cast<size_t>(i)].empty()) continue;
      EXPECT_EQ(store.Rows(group, i), env->rows());
      EXPECT_EQ(store.Cols(group, i), env->cols());
      EXPECT_EQ(StoredLocal(store, group, i), live[static_cast<size_t>(i)]) << "step " << t;
      EXPECT_EQ(store.SafeMask(group, i), safe[static_cast<size_t>(i)]);
    }
    if (all_connected) {
      std::vector<float> stored(static_cast<size_t>(global_size));
      store.EncodeGlobal(group, stored.data(), summary);
      EXPECT_EQ(stored, live_global) << "step " << t;
    }
    grids.insert({env->rows(), env->cols()});
    if (!live[0].empty() && t % 7 == 0) kept.emplace_back(group, live[0]);
    group = (group + (env->done() ? 2 : 1)) % store.capacity_groups();
    if (env->done()) {
      env = envs[static_cast<size_t>(++e % 3)].get();
      env->Reset(next_seed++);
    }
  }
  EXPECT_EQ(grids.size(), 3u);
  // The checkpoint keeps each snapshot's grid.
  std::vector<uint8_t> bytes;
  store.Save(bytes);
  TransitionStore back(8, 7, 3, 30'000, world::ObsKind::kLocal, frame, false, true);
  back.Load(bytes.data(), bytes.size(), "replay.bin");
  ASSERT_GT(kept.size(), 20u);
  for (const auto& [g, want] : kept) EXPECT_EQ(StoredLocal(back, g, 0), want);
  // A store of one grid takes that grid only; a sized one none larger than its own.
  TransitionStore fixed(8, 7, 3, 3000, world::ObsKind::kLocal, frame);
  envs[0]->Reset(1);
  EXPECT_THROW(fixed.Stage(*envs[0], 0), InputError);
  TransitionStore small(5, 4, 3, 3000, world::ObsKind::kLocal, frame, false, true);
  envs[1]->Reset(1);
  EXPECT_THROW(small.Stage(*envs[1], 0), InputError);
  // A checkpoint whose snapshot claims a grid larger than the store's is refused (a record
  // ends with its grid's rows and cols).
  std::vector<uint8_t> bad = bytes;
  bad[bad.size() - 2] = 9;
  try {
    back.Load(bad.data(), bad.size(), "replay.bin");
    FAIL() << "a checkpoint of larger grids loaded";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("replay.bin: corrupt replay buffer (a 9x7 snapshot"),
              std::string::npos)
        << err.what();
  }
}

TEST(TransitionStoreTest, GlobalStateEqualsTheUgvViewWhenEveryoneIsConnected) {
  auto world = MakeTestWorld(5, 5, 2, [](ScenarioConfig& c) { c.map.obstacles = 2; });
  Env env(world);
  env.Reset(3);
  TransitionStore store(5, 5, 2, 20'000, world::ObsKind::kLocal);
  Rng rng(3);
  uint64_t next_seed = 4;
  int64_t group = 0;
  for (int t = 0; t < 500; ++t) {
    if (env.done()) env.Reset(next_seed++);
    const std::vector<float> live = LiveGlobal(env);
    const int wrote = PlayStep(env, store, rng, next_seed);
    EXPECT_EQ(StoredGlobal(store, group), live) << "step " << t;
    if (env.done()) {
      EXPECT_EQ(StoredGlobal(store, store.Next(group)), LiveGlobal(env));
    }
    group = (group + wrote) % store.capacity_groups();
  }
}

TEST(TransitionStoreTest, RingWrapsAndSamplesOnlyTransitionGroups) {
  // 3-step episodes (3 transition groups + 1 final) in a ring of 7 groups.
  auto world = MakeTestWorld(5, 5, 2, [](ScenarioConfig& c) { c.fleet.endurance_s = 30; });
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 2, 2 * 7 + 1, world::ObsKind::kLocal);
  ASSERT_EQ(store.capacity_groups(), 7);
  EXPECT_EQ(store.num_transition_groups(), 0);
  Rng rng(5);
  uint64_t next_seed = 2;
  // Oracle of every group ever written (absolute index): final?, live encoding of UAV 0.
  std::vector<bool> final_group;
  std::vector<std::vector<float>> encoding;
  for (int t = 0; t < 40; ++t) {
    if (env.done()) env.Reset(next_seed++);
    final_group.push_back(false);
    encoding.push_back(LiveLocal(env, 0, world::ObsKind::kLocal));
    PlayStep(env, store, rng, next_seed);
    if (env.done()) {
      final_group.push_back(true);
      encoding.push_back(LiveLocal(env, 0, world::ObsKind::kLocal));
    }
    const auto total = static_cast<int64_t>(final_group.size());
    const int64_t cap = store.capacity_groups();
    std::set<int64_t> expected;
    for (int64_t a = std::max<int64_t>(0, total - cap); a < total; ++a) {
      EXPECT_EQ(StoredLocal(store, a % cap, 0), encoding[static_cast<size_t>(a)]);
      if (!final_group[static_cast<size_t>(a)] && a != total - 1) {
        expected.insert(a % cap);
        // The successor in the ring is the next snapshot in time.
        EXPECT_EQ(StoredLocal(store, store.Next(a % cap), 0), encoding[static_cast<size_t>(a + 1)]);
      }
    }
    for (int64_t g = 0; g < cap; ++g) {
      EXPECT_EQ(store.IsTransitionGroup(g), expected.count(g) == 1) << "t " << t << " g " << g;
    }
    EXPECT_EQ(store.num_transition_groups(), static_cast<int64_t>(expected.size()));
    EXPECT_EQ(store.num_transitions(), 2 * static_cast<int64_t>(expected.size()));
    if (expected.empty()) continue;
    std::map<int64_t, int> seen;
    for (int k = 0; k < 2000; ++k) ++seen[store.SampleGroup(rng)];
    for (const auto& [g, count] : seen) EXPECT_EQ(expected.count(g), 1u) << g;
    EXPECT_EQ(seen.size(), expected.size());  // every transition group is drawn
  }
  EXPECT_GT(final_group.size(), 3 * static_cast<size_t>(store.capacity_groups()));
}

TEST(TransitionStoreTest, SampleOwnReturnsOnlyThatUav) {
  auto world = MakeTestWorld(5, 5, 3, [](ScenarioConfig& c) { c.fleet.endurance_s = 200; });
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 3, 3 * 500, world::ObsKind::kLocal);
  Rng rng(9);
  uint64_t next_seed = 2;
  Fill(env, store, rng, next_seed, 900);
  for (int uav = 0; uav < 3; ++uav) {
    std::set<int64_t> groups;
    for (int k = 0; k < 5000; ++k) {
      const TransitionId id = store.SampleOwn(uav, rng);
      ASSERT_EQ(id.uav, uav);
      ASSERT_TRUE(store.IsTransitionGroup(id.group));
      groups.insert(id.group);
    }
    EXPECT_GT(groups.size(), 250u);
  }
  // Shared draws are uniform over UAVs too.
  int per_uav[3] = {0, 0, 0};
  const int draws = 30'000;
  for (int k = 0; k < draws; ++k) {
    const TransitionId id = store.SampleShared(rng);
    ASSERT_TRUE(store.IsTransitionGroup(id.group));
    ++per_uav[id.uav];
  }
  for (int c : per_uav) EXPECT_NEAR(c / static_cast<double>(draws), 1.0 / 3, 0.02);
}

TEST(TransitionStoreTest, FailedUavsAreNeverSampled) {
  auto world = MakeTestWorld(5, 5, 3, [](ScenarioConfig& c) {
    c.fleet.endurance_s = 200;
    c.faults.failure.push_back({.uav = 1, .at_step = 3, .after_cells = -1});
    c.faults.failure.push_back({.uav = 2, .at_step = -1, .after_cells = 2});
  });
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 3, 3 * 2000, world::ObsKind::kLocal);
  Rng rng(4);
  uint64_t next_seed = 2;
  Fill(env, store, rng, next_seed, 3000);
  int failed_snapshots = 0;
  int failed_in_step = 0;
  for (int64_t g = 0; g < store.capacity_groups(); ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    for (int u = 0; u < 3; ++u) {
      failed_snapshots += store.Alive(g, u) ? 0 : 1;
      // The step in which a UAV fails has no bootstrap for it, the group goes on.
      if (store.Alive(g, u) && !store.Alive(store.Next(g), u)) {
        EXPECT_TRUE(store.Terminal(g, u));
        failed_in_step += store.Terminal(g) ? 0 : 1;
      }
    }
  }
  EXPECT_GT(failed_snapshots, 500);
  EXPECT_GT(failed_in_step, 50);
  for (int k = 0; k < 20'000; ++k) {
    const TransitionId id = store.SampleShared(rng);
    ASSERT_TRUE(store.Alive(id.group, id.uav));
    const TransitionId own = store.SampleOwn(k % 3, rng);
    ASSERT_TRUE(store.Alive(own.group, own.uav));
  }
}

TEST(TransitionStoreTest, UavAliveInOneGroupIsStillFoundExactly) {
  // UAV 1 fails after the first step of a long episode: one own transition among ~2000 groups,
  // so the rejection loop often gives up and the exact scan must find it.
  auto world = MakeTestWorld(20, 20, 2, [](ScenarioConfig& c) {
    c.map.obstacles = 0;
    c.fleet.endurance_s = 20'000;
    c.faults.failure.push_back({.uav = 1, .at_step = 1, .after_cells = -1});
  });
  Env env(world);
  env.Reset(1);
  TransitionStore store(20, 20, 2, 2 * 4000, world::ObsKind::kLocal);
  Rng rng(2);
  uint64_t next_seed = 2;
  for (int t = 0; t < 1999; ++t) PlayStep(env, store, rng, next_seed);
  ASSERT_FALSE(env.done());
  for (int k = 0; k < 20; ++k) {
    const TransitionId id = store.SampleOwn(1, rng);
    EXPECT_EQ(id.group, 0);
    EXPECT_EQ(id.uav, 1);
  }
  EXPECT_TRUE(store.Terminal(0, 1));
  EXPECT_FALSE(store.Terminal(0, 0));
}

TEST(TransitionStoreTest, UavNeverAliveCannotBeSampled) {
  auto world = MakeTestWorld(5, 5, 2, [](ScenarioConfig& c) {
    c.faults.failure.push_back({.uav = 1, .at_step = 0, .after_cells = -1});
  });
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 2, 2 * 100, world::ObsKind::kLocal);
  Rng rng(2);
  uint64_t next_seed = 2;
  Fill(env, store, rng, next_seed, 20);
  EXPECT_THROW(store.SampleOwn(1, rng), std::logic_error);
  EXPECT_EQ(store.SampleOwn(0, rng).uav, 0);
  // TrySampleOwn says so and leaves its output alone; for UAV 0 it draws as SampleOwn does.
  TransitionId id{-7, -7};
  EXPECT_FALSE(store.TrySampleOwn(1, rng, id));
  EXPECT_EQ(id.group, -7);
  Rng a(5), b(5);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(store.TrySampleOwn(0, a, id));
    const TransitionId want = store.SampleOwn(0, b);
    EXPECT_EQ(id.group, want.group);
    EXPECT_EQ(id.uav, 0);
  }
}

TEST(TransitionStoreTest, JointRewardSumsAliveUavs) {
  auto world = MakeTestWorld(5, 5, 3);
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 3, 3 * 100, world::ObsKind::kLocal);
  Rng rng(2);
  uint64_t next_seed = 2;
  for (int t = 0; t < 5; ++t) {
    PlayStep(env, store, rng, next_seed);
    const float joint = env.last_step(0).reward + env.last_step(1).reward + env.last_step(2).reward;
    EXPECT_FLOAT_EQ(store.JointReward(t), joint);
    if (env.done()) break;
  }
}

TEST(TransitionStoreTest, RejectsGridsAndFleetsItCannotHold) {
  try {
    TransitionStore store(256, 10, 2, 1000, world::ObsKind::kLocal);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("256x10"), std::string::npos) << e.what();
  }
  try {
    TransitionStore store(10, 300, 2, 1000, world::ObsKind::kLocal);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("10x300"), std::string::npos) << e.what();
  }
  try {
    TransitionStore store(10, 10, world::kMaxUavs + 1, 1000, world::ObsKind::kLocal);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("65 UAVs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TransitionStore(10, 10, 4, 7, world::ObsKind::kLocal), InputError);
  EXPECT_NO_THROW(TransitionStore(255, 255, 8, 16, world::ObsKind::kLocal));
}

TEST(TransitionStoreTest, BytesPerTransitionMeetsTheBudget) {
  EXPECT_EQ(TransitionStore::BytesPerTransition(5, 5, 2), 25 + 16);
  EXPECT_EQ(TransitionStore::BytesPerTransition(15, 15, 5), 225 + 28);
  EXPECT_LE(TransitionStore::BytesPerTransition(5, 5, 2), 5 * 5 + 64);
  EXPECT_LE(TransitionStore::BytesPerTransition(15, 15, 5), 15 * 15 + 64);
  EXPECT_LE(TransitionStore::BytesPerTransition(255, 255, 8), 255 * 255 + 64);
}

// Resident memory of this process in bytes.
int64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t pages = 0;
  int64_t resident = 0;
  statm >> pages >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(TransitionStoreTest, FilledStoreUsesCapacityTimesRecordBytes) {
  for (const auto& [rows, uavs] : {std::pair{5, 2}, std::pair{15, 5}}) {
    auto world =
        MakeTestWorld(rows, rows, uavs, [](ScenarioConfig& c) { c.fleet.endurance_s = 300; });
    Env env(world);
    env.Reset(1);
    const int64_t capacity = 100'000;
    const int64_t record = TransitionStore::BytesPerTransition(rows, rows, uavs);
    const int64_t buffer = capacity / uavs * uavs * record;
    // Return the heap's free pages first: glibc would otherwise serve the buffer from resident
    // memory that earlier tests freed, hiding its growth.
    malloc_trim(0);
    const int64_t before = ResidentBytes();
    TransitionStore store(rows, rows, uavs, capacity, world::ObsKind::kLocal);
    const int64_t constructed = ResidentBytes();
    // Pages are touched only on first write.
    EXPECT_LT(constructed - before, buffer / 4) << rows;
    Rng rng(1);
    uint64_t next_seed = 2;
    int64_t groups = 0;  // past the capacity: the ring has wrapped
    while (groups < store.capacity_groups() + 100) groups += PlayStep(env, store, rng, next_seed);
    const int64_t filled = ResidentBytes();
    EXPECT_GT(filled - before, buffer * 8 / 10) << rows;
    EXPECT_LT(filled - before, buffer * 3 / 2 + (4 << 20)) << rows;
    // The checkpoint holds exactly the records plus a fixed header and one staging group.
    std::vector<uint8_t> saved;
    store.Save(saved);
    const int64_t overhead = static_cast<int64_t>(saved.size()) - buffer;
    EXPECT_EQ(overhead, 112 + uavs + uavs * record) << rows;
  }
}

// ---------------------------------------------------------------------------- checkpoints

void ExpectSameStore(const TransitionStore& a, const TransitionStore& b) {
  ASSERT_EQ(a.num_transition_groups(), b.num_transition_groups());
  for (int64_t g = 0; g < a.capacity_groups(); ++g) {
    ASSERT_EQ(a.IsTransitionGroup(g), b.IsTransitionGroup(g));
    if (!a.IsTransitionGroup(g)) continue;
    EXPECT_EQ(StoredGlobal(a, g), StoredGlobal(b, g));
    EXPECT_EQ(a.Terminal(g), b.Terminal(g));
    for (int u = 0; u < a.uavs(); ++u) {
      ASSERT_EQ(a.Alive(g, u), b.Alive(g, u));
      EXPECT_EQ(a.Action(g, u), b.Action(g, u));
      EXPECT_EQ(a.Reward(g, u), b.Reward(g, u));
      EXPECT_EQ(a.LegalMask(g, u), b.LegalMask(g, u));
      EXPECT_EQ(a.Expert(g, u), b.Expert(g, u));
      EXPECT_EQ(a.ExpertAction(g, u), b.ExpertAction(g, u));
      for (int m = 0; m < world::kNumMoves; ++m)
        EXPECT_EQ(a.ExtraSteps(g, u, m), b.ExtraSteps(g, u, m));
      EXPECT_EQ(StoredLocal(a, g, u), StoredLocal(b, g, u));
    }
  }
}

TEST(TransitionStoreTest, ExpertMarksFlagOneUavsTransitionAndSurviveACheckpoint) {
  auto world = MakeTestWorld(5, 5, 2);
  Env env(world);
  env.Reset(4);
  TransitionStore store(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  Rng rng(5);
  // Steps alternate: UAV 0 marked on even steps, UAV 1 on odd ones.
  std::vector<int64_t> groups;
  for (int t = 0; t < 8 && !env.done(); ++t) {
    for (int i = 0; i < 2; ++i) {
      store.Stage(env, i);
      if (i == t % 2) store.MarkExpert(i);
      env.Choose(i, RandomLegalMove(env, i, rng));
    }
    env.Step();
    store.Commit(env);
    groups.push_back(store.newest_group());
  }
  ASSERT_GE(groups.size(), 4u);
  for (size_t t = 0; t < groups.size(); ++t) {
    EXPECT_EQ(store.Expert(groups[t], 0), t % 2 == 0) << t;
    EXPECT_EQ(store.Expert(groups[t], 1), t % 2 == 1) << t;
  }
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  loaded.Load(saved.data(), saved.size(), "ckpt/replay.bin");
  ExpectSameStore(store, loaded);
}

TEST(TransitionStoreTest, LabelsKeepThePlannersMoveBesideTheMoveFlown) {
  // learner.expert_labels: UAV 0 is labelled with each of the four moves in turn, whatever it
  // flies; UAV 1 flies the planner's move on odd steps (MarkExpert) and is unlabelled on even
  // ones. The legal mask and the action flown read back unchanged.
  auto world = MakeTestWorld(5, 5, 2);
  Env env(world);
  env.Reset(6);
  TransitionStore store(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  Rng rng(8);
  struct Step {
    int64_t group;
    int flown0, label0, flown1;
    uint8_t legal0;
  };
  std::vector<Step> steps;
  for (int t = 0; t < 12 && !env.done(); ++t) {
    Step st{};
    store.Stage(env, 0);
    st.label0 = t % 4;
    store.Label(0, static_cast<world::Move>(st.label0));
    st.legal0 = env.LegalMask(0);
    const world::Move m0 = RandomLegalMove(env, 0, rng);
    st.flown0 = static_cast<int>(m0);
    env.Choose(0, m0);
    store.Stage(env, 1);
    if (t % 2 == 1) store.MarkExpert(1);
    const world::Move m1 = RandomLegalMove(env, 1, rng);
    st.flown1 = static_cast<int>(m1);
    env.Choose(1, m1);
    env.Step();
    store.Commit(env);
    st.group = store.newest_group();
    steps.push_back(st);
  }
  ASSERT_GE(steps.size(), 8u);
  int differs = 0;
  for (size_t t = 0; t < steps.size(); ++t) {
    const Step& st = steps[t];
    EXPECT_TRUE(store.Expert(st.group, 0)) << t;
    EXPECT_EQ(store.Action(st.group, 0), st.flown0) << t;
    EXPECT_EQ(store.ExpertAction(st.group, 0), st.label0) << t;
    EXPECT_EQ(store.LegalMask(st.group, 0), st.legal0) << t;
    differs += st.flown0 != st.label0 ? 1 : 0;
    EXPECT_EQ(store.Expert(st.group, 1), t % 2 == 1) << t;
    EXPECT_EQ(store.Action(st.group, 1), st.flown1) << t;
    EXPECT_EQ(store.ExpertAction(st.group, 1), st.flown1) << t;  // flown = demonstrated
  }
  EXPECT_GT(differs, 0) << "no label differs from the move flown";
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  loaded.Load(saved.data(), saved.size(), "ckpt/replay.bin");
  ExpectSameStore(store, loaded);
}

TEST(TransitionStoreTest, MoveStepsKeepThePlannersForeseenStepsPerMove) {
  // learner.margin_costs: a store made with move_steps keeps, per UAV-transition, four
  // foreseen-steps nibbles beside the label (0-14, more stored as 14, -1 unknown); a
  // transition without LabelSteps, and every transition of a store without them, reads -1.
  // They survive a checkpoint, and a store of the other kind refuses it.
  auto world = MakeTestWorld(5, 5, 2);
  Env env(world);
  env.Reset(6);
  TransitionStore store(5, 5, 2, 2 * 200, world::ObsKind::kLocal, {}, true);
  TransitionStore plain(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  EXPECT_TRUE(store.move_steps());
  EXPECT_FALSE(plain.move_steps());
  EXPECT_EQ(TransitionStore::BytesPerTransition(5, 5, 2, true),
            TransitionStore::BytesPerTransition(5, 5, 2) + 2);
  Rng rng(8);
  std::vector<std::pair<int64_t, std::array<int, 4>>> labelled;
  for (int t = 0; t < 12 && !env.done(); ++t) {
    std::array<int, 4> extra{};
    for (int m = 0; m < 4; ++m) extra[static_cast<size_t>(m)] = (t + 5 * m) % 18 - 1;
    for (int i = 0; i < 2; ++i) {
      store.Stage(env, i);
      plain.Stage(env, i);
      if (i == 0) store.LabelSteps(0, extra);
      const world::Move m = RandomLegalMove(env, i, rng);
      env.Choose(i, m);
    }
    env.Step();
    store.Commit(env);
    plain.Commit(env);
    labelled.push_back({store.newest_group(), extra});
  }
  ASSERT_GE(labelled.size(), 8u);
  for (const auto& [group, extra] : labelled) {
    for (int m = 0; m < 4; ++m) {
      const int want = std::min(extra[static_cast<size_t>(m)], TransitionStore::kMaxExtraSteps);
      EXPECT_EQ(store.ExtraSteps(group, 0, m), want) << group << " move " << m;
      EXPECT_EQ(store.ExtraSteps(group, 1, m), -1) << group << " move " << m;
      EXPECT_EQ(plain.ExtraSteps(group, 0, m), -1) << group << " move " << m;
    }
  }
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(5, 5, 2, 2 * 200, world::ObsKind::kLocal, {}, true);
  loaded.Load(saved.data(), saved.size(), "ckpt/replay.bin");
  ExpectSameStore(store, loaded);
  TransitionStore other(5, 5, 2, 2 * 200, world::ObsKind::kLocal);
  EXPECT_THROW(other.Load(saved.data(), saved.size(), "ckpt/replay.bin"), InputError);
}

TEST(TransitionStoreTest, SaveLoadRoundTripIsExact) {
  auto world = MakeTestWorld(6, 7, 3, FaultyComms);
  Env env(world);
  env.Reset(1);
  TransitionStore store(6, 7, 3, 3 * 400, world::ObsKind::kLocal);
  Rng rng(3);
  uint64_t next_seed = 2;
  for (int t = 0; t < 1000; ++t) PlayStep(env, store, rng, next_seed);  // wrapped
  // Save mid-step, with a UAV staged.
  if (env.done()) env.Reset(next_seed++);
  store.Stage(env, 0);
  std::vector<uint8_t> saved;
  store.Save(saved);
  TransitionStore loaded(6, 7, 3, 3 * 400, world::ObsKind::kLocal);
  loaded.Load(saved.data(), saved.size(), "ckpt/replay.bin");
  ExpectSameStore(store, loaded);
  std::vector<uint8_t> again;
  loaded.Save(again);
  EXPECT_EQ(again, saved);

  // Both go on identically: same draws, same writes.
  Rng rng_a(7);
  Rng rng_b(7);
  for (int k = 0; k < 100; ++k) {
    const TransitionId a = store.SampleShared(rng_a);
    const TransitionId b = loaded.SampleShared(rng_b);
    EXPECT_EQ(a.group, b.group);
    EXPECT_EQ(a.uav, b.uav);
  }
  Env env_b = env;
  Rng play_a(8);
  Rng play_b(8);
  uint64_t seed_a = 100;
  uint64_t seed_b = 100;
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i)) continue;
    if (i > 0) store.Stage(env, i);
    env.Choose(i, RandomLegalMove(env, i, play_a));
  }
  env.Step();
  store.Commit(env);
  for (int i = 0; i < env_b.num_uavs(); ++i) {
    if (!env_b.alive(i)) continue;
    if (i > 0) loaded.Stage(env_b, i);
    env_b.Choose(i, RandomLegalMove(env_b, i, play_b));
  }
  env_b.Step();
  loaded.Commit(env_b);
  for (int t = 0; t < 50; ++t) {
    PlayStep(env, store, play_a, seed_a);
    PlayStep(env_b, loaded, play_b, seed_b);
  }
  store.Save(saved);
  loaded.Save(again);
  EXPECT_EQ(again, saved);
}

TEST(TransitionStoreTest, LoadRejectsTruncatedAndMismatchedInput) {
  auto world = MakeTestWorld(5, 5, 2);
  Env env(world);
  env.Reset(1);
  TransitionStore store(5, 5, 2, 2 * 100, world::ObsKind::kLocal);
  Rng rng(3);
  uint64_t next_seed = 2;
  for (int t = 0; t < 30; ++t) PlayStep(env, store, rng, next_seed);
  std::vector<uint8_t> saved;
  store.Save(saved);
  for (size_t cut : {size_t{0}, size_t{5}, size_t{8}, size_t{40}, size_t{96}, saved.size() / 2,
                     saved.size() - 1}) {
    TransitionStore target(5, 5, 2, 2 * 100, world::ObsKind::kLocal);
    try {
      target.Load(saved.data(), cut, "run/replay.bin");
      FAIL() << "no error at " << cut;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("run/replay.bin"), std::string::npos) << e.what();
    }
  }
  std::vector<uint8_t> longer = saved;
  longer.push_back(0);
  TransitionStore target(5, 5, 2, 2 * 100, world::ObsKind::kLocal);
  EXPECT_THROW(target.Load(longer.data(), longer.size(), "x"), InputError);
  for (auto* other : {new TransitionStore(5, 6, 2, 2 * 100, world::ObsKind::kLocal),
                      new TransitionStore(5, 5, 2, 2 * 101, world::ObsKind::kLocal),
                      new TransitionStore(5, 5, 2, 2 * 100, world::ObsKind::kLocalOnly)}) {
    try {
      other->Load(saved.data(), saved.size(), "run/replay.bin");
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("run/replay.bin"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("does not match"), std::string::npos) << e.what();
    }
    delete other;
  }
  // A corrupt position would index outside the grid when encoded.
  std::vector<uint8_t> corrupt = saved;
  corrupt[corrupt.size() - 2 * TransitionStore::BytesPerTransition(5, 5, 2) + 25] = 7;
  EXPECT_THROW(target.Load(corrupt.data(), corrupt.size(), "x"), InputError);
  // The failed loads left the target usable: a good one still works.
  target.Load(saved.data(), saved.size(), "x");
  ExpectSameStore(store, target);
}

}  // namespace
}  // namespace sert::replay
