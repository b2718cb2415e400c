// The training hot path allocates nothing (STYLE.md: "All memory is allocated once; the hot
// loop allocates nothing"). This test binary replaces malloc with a counting wrapper around
// glibc's allocator and asserts zero calls during forward, backward, loss, Adam and target
// updates of the primary network (dense and sparse first layer, both grid sizes) and the
// mixers, and during the rollout planner's steps (strong-dagger's labelling teacher). Eigen's
// GEMM would allocate its packing blocks on the heap above 128 KiB; see gemm.h.
//
// Under AddressSanitizer the sanitizer owns malloc, so the test is compiled out there.
#if !defined(__SANITIZE_ADDRESS__)

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "sert/nn/adam.h"
#include "sert/nn/loss.h"
#include "sert/nn/mixers.h"
#include "sert/nn/mlp.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/learned_lookahead.h"
#include "sert/planners/greedy.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/presets.h"
#include "sert/train/evaluate.h"
#include "sert/train/trainer.h"
#include "sert/world/world.h"
#include "test_util.h"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void __libc_free(void* p);
}

// The replacements run from the first allocation on, before a sanitizer's runtime is set up
// (the dynamic loader allocates while ASan installs its interceptors): they touch the flags
// through compiler builtins only (no function call, which an unoptimized instrumented build
// would make) and are not instrumented themselves.
#define SERT_UNINSTRUMENTED __attribute__((no_sanitize("address", "undefined")))

namespace {
bool g_counting = false;  // read and written with __atomic builtins
long g_allocations = 0;
SERT_UNINSTRUMENTED inline void Count() {
  if (__atomic_load_n(&g_counting, __ATOMIC_RELAXED)) {
    __atomic_fetch_add(&g_allocations, 1, __ATOMIC_RELAXED);
  }
}
}  // namespace

// glibc lets a program replace malloc by defining these four (glibc manual, "Replacing
// malloc"); memalign and friends stay glibc's, and all of them share one heap.
extern "C" SERT_UNINSTRUMENTED void* malloc(size_t size) {
  Count();
  return __libc_malloc(size);
}
extern "C" SERT_UNINSTRUMENTED void* calloc(size_t n, size_t size) {
  Count();
  return __libc_calloc(n, size);
}
extern "C" SERT_UNINSTRUMENTED void* realloc(void* p, size_t size) {
  Count();
  return __libc_realloc(p, size);
}
extern "C" SERT_UNINSTRUMENTED void free(void* p) { __libc_free(p); }

namespace sert::nn {
namespace {

using testutil::RandomMatrix;
using testutil::RandomPlanes;

// Allocations made while f runs.
template <typename F>
long AllocationsDuring(F&& f) {
  __atomic_store_n(&g_allocations, 0, __ATOMIC_SEQ_CST);
  __atomic_store_n(&g_counting, true, __ATOMIC_SEQ_CST);
  f();
  __atomic_store_n(&g_counting, false, __ATOMIC_SEQ_CST);
  return __atomic_load_n(&g_allocations, __ATOMIC_SEQ_CST);
}

// Under AddressSanitizer the sanitizer's runtime may own malloc, so that the definitions
// above are never called: the counter would see nothing and the zero checks would pass
// vacuously. There (only there) the checks are skipped when the counter sees no allocation
// of a vector that escapes; the release build (ctest label unit) always counts.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

float* volatile g_escaped = nullptr;  // the vector's data escapes: no allocation is elided

long AllocationsOfAVector() {
  return AllocationsDuring([] {
    std::vector<float> v(1000);
    v[0] = 1;
    g_escaped = v.data();
  });
}

#define SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC()                             \
  if (kSanitized && AllocationsOfAVector() == 0) {                              \
    GTEST_SKIP() << "the sanitizer owns malloc here; the release build counts"; \
  }

TEST(NoAllocation, CounterSeesAllocations) {
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  EXPECT_GE(AllocationsOfAVector(), 1);
}

void PrimaryStepAllocatesNothing(int in, SparseInput sparse, double density) {
  const int batch = 64;
  ParamStore online, target;
  Mlp q(online, "q", {in, 128, 64, 4}, batch, 1, {.sparse_input = sparse});
  Mlp q_target(target, "q", {in, 128, 64, 4}, batch, 1, {.sparse_input = sparse});
  Adam adam(online, {.lr = 5e-4f, .max_grad_norm = 10.0f});
  Rng rng(2);
  const Matrix x = RandomPlanes(in, batch, density, rng);
  const Matrix x_next = RandomPlanes(in, batch, density, rng);
  std::vector<int32_t> actions(batch, 1);
  std::vector<float> y(batch), taken(batch), dq(batch), next_max(batch);
  Matrix d_out(4, batch);
  auto step = [&] {
    MaxOverActions(q_target.Forward(x_next), next_max);
    for (int b = 0; b < batch; ++b) y[b] = 0.5f + 0.99f * next_max[b];
    online.ZeroGrad();
    GatherActions(q.Forward(x), actions, taken);
    MseLoss(taken, y, dq);
    ScatterActions(dq, actions, d_out);
    q.Backward(d_out);
    adam.Step();
    SoftUpdate(online, target, 0.01f);
  };
  step();  // nothing is allocated lazily either, but the first call is not the claim
  EXPECT_EQ(AllocationsDuring(step), 0) << "in " << in;
  EXPECT_EQ(q.Layer(0).LastForwardSparse(), sparse != SparseInput::kOff);
}

TEST(NoAllocation, PrimaryTrainStep) {
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  PrimaryStepAllocatesNothing(125, SparseInput::kAuto, 0.1);
  PrimaryStepAllocatesNothing(125, SparseInput::kOff, 0.1);
  PrimaryStepAllocatesNothing(1125, SparseInput::kAuto, 0.1);
  PrimaryStepAllocatesNothing(1125, SparseInput::kOff, 0.1);
}

TEST(NoAllocation, MixersForwardBackward) {
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  const int n = 5, s = (n + 2) * 225 + 1, batch = 64;
  ParamStore store;
  SertMixer sert(store, "sert", n, s, batch, 1);
  QmixMixer qmix(store, "qmix", n, s, batch, 2);
  VdnMixer vdn(n, s, batch);
  // Per-UAV weights over a summary-like layout: 3·8² blocks, N slots of 3, 2 scalars.
  const int head = 192, s_per = head + 3 * n + 2;
  SertMixer per_uav(store, "per_uav", n, s_per, batch, 4,
                    {.per_agent_offset = head, .per_agent_width = 3});
  Adam adam(store, {.group_lr = sert.GroupLearningRates()});
  Rng rng(3);
  const Matrix qs = RandomMatrix(n, batch, rng);
  const Matrix state = RandomPlanes(s, batch, 0.1, rng);
  const Matrix dense_state = RandomMatrix(s, batch, rng);
  const Matrix g = RandomMatrix(1, batch, rng);
  const Matrix summary = RandomMatrix(s_per, batch, rng);
  auto step = [&] {
    store.ZeroGrad();
    for (Mixer* m : std::initializer_list<Mixer*>{&sert, &qmix, &vdn}) {
      m->Forward(qs, state);
      m->Backward(g);
    }
    sert.Forward(qs, dense_state);  // the dense path of the 256-wide hypernetwork
    sert.Backward(g);
    sert.ComputeWeights(state);
    per_uav.Forward(qs, summary);
    per_uav.Backward(g);
    per_uav.ComputeWeights(summary.leftCols(1));
    adam.Step();
  };
  step();
  EXPECT_EQ(AllocationsDuring(step), 0);
}

// The rollout planner labels every UAV-step of a strong-dagger training (learner.expert_labels),
// so its step is part of the hot loop: after the first step has sized its scratch, a step's
// lookahead (Decide, on the first UAV's Act) and every UAV's move allocate nothing.
// Every alive UAV's move from `policy` allocates nothing, counted from the third step of an
// episode of `env` on 20 steps or more.
void PolicyStepsAllocateNothing(world::Env& env, world::Policy& policy) {
  env.Reset(planners::EpisodeSeed(1, 0));
  policy.BeginEpisode(env, planners::PolicySeed(planners::EpisodeSeed(1, 0)));
  auto choose = [&] {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (env.alive(i)) env.Choose(i, policy.Act(env, i));
    }
  };
  int counted = 0;
  for (int step = 0; step < 30 && !env.done(); ++step) {
    if (step < 2) {
      choose();
    } else {
      EXPECT_EQ(AllocationsDuring(choose), 0) << policy.Name() << " step " << step;
      ++counted;
    }
    env.Step();
    policy.EndStep(env);
  }
  EXPECT_GE(counted, 20);
}

TEST(NoAllocation, RolloutPlannerStep) {
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  world::Env env(world::World::Make(world::PresetScenario("paper-large")));
  planners::GreedyRolloutPolicy planner;
  PolicyStepsAllocateNothing(env, planner);
}

TEST(NoAllocation, EnvStepWithTheLoggedMerge) {
  // 70 x 70 cells (over MergeMode::kAuto's threshold), 16 UAVs flying greedy moves.
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  world::ScenarioConfig cfg = world::PresetScenario("paper-large");
  cfg.area.width_m = cfg.area.height_m = 70 * cfg.area.cell_m;
  cfg.fleet.uavs = 16;
  cfg.fleet.endurance_s = 100000;
  world::Env env(world::World::Make(cfg));
  planners::GreedyPolicy greedy;
  env.Reset(planners::EpisodeSeed(1, 0));
  greedy.BeginEpisode(env, 1);
  std::vector<world::Move> moves(16);
  int counted = 0;
  for (int step = 0; step < 40 && !env.done(); ++step) {
    for (int i = 0; i < env.num_uavs(); ++i) moves[static_cast<size_t>(i)] = greedy.Act(env, i);
    auto advance = [&] {
      for (int i = 0; i < env.num_uavs(); ++i) env.Choose(i, moves[static_cast<size_t>(i)]);
      env.Step();
    };
    if (step < 2) {
      advance();
    } else {
      EXPECT_EQ(AllocationsDuring(advance), 0) << "step " << step;
      ++counted;
    }
    greedy.EndStep(env);
  }
  EXPECT_GE(counted, 30);
}

TEST(NoAllocation, WindowObservationOnACroppedGrid) {
  // 96 x 96 cells (over kWindowWholeSide: searched on a crop, seeded from the block guide),
  // 16 UAVs flying greedy moves, every UAV's window observation encoded each step.
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  world::ScenarioConfig cfg = world::PresetScenario("paper-large");
  cfg.area.width_m = cfg.area.height_m = 96 * cfg.area.cell_m;
  cfg.fleet.uavs = 16;
  cfg.fleet.endurance_s = 100000;
  world::Env env(world::World::Make(cfg));
  planners::GreedyPolicy greedy;
  env.Reset(planners::EpisodeSeed(1, 0));
  greedy.BeginEpisode(env, 1);
  const world::ObsSpec frame = world::ObsFrame::kWindow;
  std::vector<float> obs(static_cast<size_t>(world::LocalObsSize(env.rows(), env.cols(), frame)));
  world::LocalScratch scratch;
  int counted = 0;
  for (int step = 0; step < 40 && !env.done(); ++step) {
    auto encode = [&] {
      for (int i = 0; i < env.num_uavs(); ++i) {
        world::EncodeLocal(world::MakeLocalView(env, i, world::ObsKind::kLocal, scratch, frame),
                           obs.data());
      }
    };
    if (step < 2) {
      encode();
    } else {
      EXPECT_EQ(AllocationsDuring(encode), 0) << "step " << step;
      ++counted;
    }
    for (int i = 0; i < env.num_uavs(); ++i) env.Choose(i, greedy.Act(env, i));
    env.Step();
    greedy.EndStep(env);
  }
  EXPECT_GE(counted, 30);
}

TEST(NoAllocation, LookaheadStep) {
  // The UGV's lookahead over models/paper-large (fault/learned_lookahead.h), to the end.
  SERT_SKIP_WHERE_THE_SANITIZER_OWNS_MALLOC();
  const auto world = world::World::Make(world::PresetScenario("paper-large"));
  const std::string run = SERT_SOURCE_DIR "/models/paper-large";
  auto learner = train::LoadTrainedLearner(run, train::ReadRunConfig(run), *world);
  fault::FaultTolerantPolicy network(learner, {}, fault::ExecutionMode::kStale, "sert-dqn");
  fault::LookaheadPolicy lookahead(network, fault::LookaheadPolicy::kMaxHorizon);
  world::Env env(world);
  PolicyStepsAllocateNothing(env, lookahead);
}

}  // namespace
}  // namespace sert::nn

#endif  // !defined(__SANITIZE_ADDRESS__)
