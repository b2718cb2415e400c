// Speed of the coverage world: UAV-steps per second with random legal moves on paper-small (5 x 5,
// 2 UAVs) and paper-large (15 x 15, 5 UAVs), with and without encoding every UAV's local
// observation every step, and the local encoder alone; the same on AR0205SR (220 x 220 cells,
// a building of the MovingAI benchmarks) with 32 UAVs, and the window observation on generated
// rooms of 32, 64 and 128 cells a side (searched whole up to 64, on a crop beyond).
// BM_EncodeWindowMission averages the window observation over a whole greedy mission.
// BM_EnvStepFullMerge: the same steps with whole maps merged at every exchange, the merge
// before it was incremental.
// Goals on the 2-core dev machine, one thread: >= 1,000,000 UAV-steps/s without encoding on
// 15 x 15 / 5 UAVs, a 5 x 5 local observation encoded in <= 1 us; on AR0205SR with 32 UAVs
// >= 5,000,000 UAV-steps/s and a window observation in <= 10 us per UAV over a mission.
// The random numbers are drawn before timing; an episode that ends is Reset (a new seed)
// inside the timed loop, as in training.
#include <benchmark/benchmark.h>

#include <bit>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sert/core/rng.h"
#include "sert/planners/planner.h"
#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/presets.h"
#include "sert/world/world.h"
#include "bench_main.h"

namespace {

using sert::world::Env;
using sert::world::Move;

// A preset, or "ar0205sr-32": AR0205SR with 32 UAVs at random starts.
std::shared_ptr<const sert::world::World> PresetWorld(const char* name) {
  if (std::string_view(name) == "ar0205sr-32") {
    sert::world::ScenarioConfig cfg = sert::world::PresetScenario("paper-large");
    cfg.map.file = SERT_MAPS_DIR "/AR0205SR.map";
    cfg.map.obstacles = 0;
    cfg.fleet.uavs = 32;
    cfg.fleet.endurance_s = 40000;
    return sert::world::World::Make(cfg);
  }
  const std::string_view n(name);
  if (n.starts_with("rooms-")) {
    // "rooms-S": an S x S grid of generated rooms (density 0.2) with 32 UAVs.
    const int side = std::stoi(std::string(n.substr(6)));
    sert::world::ScenarioConfig cfg = sert::world::PresetScenario("paper-large");
    cfg.area.width_m = cfg.area.height_m = side * cfg.area.cell_m;
    cfg.map.obstacles = 0;
    cfg.map.generator = "rooms";
    cfg.fleet.uavs = 32;
    cfg.fleet.endurance_s = 1e6;
    return sert::world::World::Make(cfg);
  }
  return sert::world::World::Make(sert::world::PresetScenario(name));
}

// Pre-drawn random numbers, cycled.
class Draws {
 public:
  Draws() : values_(1 << 16) {
    sert::Rng rng(2024);
    for (auto& v : values_) v = static_cast<uint32_t>(rng.Next() >> 32);
  }
  uint32_t Next() { return values_[next_++ & (values_.size() - 1)]; }

 private:
  std::vector<uint32_t> values_;
  size_t next_ = 0;
};

// A uniformly random legal move from a pre-drawn number: the k-th set bit of the mask.
Move PickLegal(uint8_t mask, uint32_t r) {
  const auto count = static_cast<uint32_t>(std::popcount(static_cast<unsigned>(mask)));
  uint32_t k = r % count;
  for (int m = 0; m < sert::world::kNumMoves; ++m) {
    if ((mask & (1u << m)) == 0) continue;
    if (k-- == 0) return static_cast<Move>(m);
  }
  return Move::kUp;
}

// UAV-steps per second; with `encode`, every alive UAV's local observation is encoded before
// it chooses, as a policy would.
void RunSteps(benchmark::State& state, const char* preset, bool encode, bool full_merge = false) {
  auto world = PresetWorld(preset);
  Env env(world);
  if (full_merge) env.SetMergeMode(sert::world::MergeMode::kFull);
  uint64_t seed = 1;
  env.Reset(seed);
  Draws draws;
  std::vector<float> obs(
      static_cast<size_t>(sert::world::LocalObsSize(world->rows(), world->cols())));
  sert::world::LocalScratch scratch;
  int64_t uav_steps = 0;
  int64_t episodes = 0;
  for (auto _ : state) {
    if (env.done()) {
      env.Reset(++seed);
      ++episodes;
    }
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (!env.alive(i)) continue;
      if (encode) {
        const auto view = sert::world::MakeLocalView(env, i, sert::world::ObsKind::kLocal, scratch);
        sert::world::EncodeLocal(view, obs.data());
        benchmark::DoNotOptimize(obs.data());
      }
      env.Choose(i, PickLegal(env.LegalMask(i), draws.Next()));
      ++uav_steps;
    }
    benchmark::DoNotOptimize(env.Step());
  }
  state.counters["uav_steps_per_s"] =
      benchmark::Counter(static_cast<double>(uav_steps), benchmark::Counter::kIsRate);
  state.counters["episodes"] = static_cast<double>(episodes);
}

void BM_EnvStep(benchmark::State& state, const char* preset) { RunSteps(state, preset, false); }
void BM_EnvStepFullMerge(benchmark::State& state, const char* preset) {
  RunSteps(state, preset, false, true);
}
void BM_EnvStepEncodeLocal(benchmark::State& state, const char* preset) {
  RunSteps(state, preset, true);
}

// One local observation (view + encoding) of UAV 0, mid-episode, in the given frame (the
// window frame is the default learner's: its path-distance planes take four BFS per call).
void EncodeLocalIn(benchmark::State& state, const char* preset, sert::world::ObsSpec frame) {
  auto world = PresetWorld(preset);
  Env env(world);
  env.Reset(7);
  Draws draws;
  for (int k = 0; k < 10 && !env.done(); ++k) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (env.alive(i)) env.Choose(i, PickLegal(env.LegalMask(i), draws.Next()));
    }
    env.Step();
  }
  std::vector<float> obs(
      static_cast<size_t>(sert::world::LocalObsSize(world->rows(), world->cols(), frame)));
  sert::world::LocalScratch scratch;
  for (auto _ : state) {
    const auto view =
        sert::world::MakeLocalView(env, 0, sert::world::ObsKind::kLocal, scratch, frame);
    sert::world::EncodeLocal(view, obs.data());
    benchmark::DoNotOptimize(obs.data());
    benchmark::ClobberMemory();
  }
}

void BM_EncodeLocal(benchmark::State& state, const char* preset) {
  EncodeLocalIn(state, preset, {});
}
void BM_EncodeLocalWindow(benchmark::State& state, const char* preset) {
  EncodeLocalIn(state, preset, sert::world::ObsFrame::kWindow);
}

// One local observation in the window frame, averaged over the UAVs and steps of a whole
// mission flown by greedy: every 8th step, every alive UAV's view is kept (its CDM copied, one
// copy per Env::map_id as the Env holds one map per group), then the timed loop encodes the
// kept views in turn, in the order they were made. Late in a mission the cells left are far
// from most UAVs, which the mid-episode state of BM_EncodeLocalWindow does not show.
void BM_EncodeWindowMission(benchmark::State& state, const char* preset) {
  auto world = PresetWorld(preset);
  Env env(world);
  env.Reset(7);
  auto greedy = sert::planners::MakePlanner("greedy", *world);
  greedy->BeginEpisode(env, 7);
  struct Kept {
    size_t map = 0;  // into maps
    std::vector<sert::world::Pos> others, targets;
    sert::world::LocalView view;
  };
  std::vector<Kept> kept;
  std::vector<std::vector<uint8_t>> maps;
  std::vector<int64_t> map_ids;
  const sert::world::ObsSpec frame = sert::world::ObsFrame::kWindow;
  sert::world::LocalScratch scratch;
  for (int step = 0; !env.done(); ++step) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (!env.alive(i)) continue;
      if (step % 8 == 0) {
        const auto v = sert::world::MakeLocalView(env, i, sert::world::ObsKind::kLocal, scratch,
                                                  frame);
        Kept k;
        if (v.map_id < 0 || map_ids.empty() || map_ids.back() != v.map_id) {
          maps.emplace_back(v.cdm, v.cdm + v.rows * v.cols);
          map_ids.push_back(v.map_id);
        }
        k.map = maps.size() - 1;
        k.others.assign(v.others, v.others + v.num_others);
        k.targets.assign(v.targets, v.targets + v.num_targets);
        k.view = v;
        kept.push_back(std::move(k));
      }
      env.Choose(i, greedy->Act(env, i));
    }
    env.Step();
    greedy->EndStep(env);
  }
  for (Kept& k : kept) {
    k.view.cdm = maps[k.map].data();
    k.view.map_id_cdm = k.view.cdm;
    k.view.others = k.others.data();
    k.view.targets = k.targets.data();
    k.view.target_from = nullptr;
  }
  std::vector<float> obs(
      static_cast<size_t>(sert::world::LocalObsSize(world->rows(), world->cols(), frame)));
  size_t next = 0;
  for (auto _ : state) {
    sert::world::EncodeLocal(kept[next].view, obs.data());
    next = next + 1 == kept.size() ? 0 : next + 1;
    benchmark::DoNotOptimize(obs.data());
    benchmark::ClobberMemory();
  }
  state.counters["views"] = static_cast<double>(kept.size());
  state.counters["maps"] = static_cast<double>(maps.size());
}

// The UGV's global state, for reference (QMIX / SERT-DQN's intermediate network input).
void BM_EncodeGlobal(benchmark::State& state, const char* preset) {
  auto world = PresetWorld(preset);
  Env env(world);
  env.Reset(7);
  std::vector<float> obs(static_cast<size_t>(
      sert::world::GlobalObsSize(world->rows(), world->cols(), world->num_uavs())));
  sert::world::Pos positions[sert::world::kMaxUavs];
  for (auto _ : state) {
    sert::world::EncodeGlobal(sert::world::MakeGlobalView(env, positions), obs.data());
    benchmark::DoNotOptimize(obs.data());
    benchmark::ClobberMemory();
  }
}

// paper-small: 5 x 5, 2 UAVs, 1 obstacle; paper-large: 15 x 15, 5 UAVs, 5 obstacles.
BENCHMARK_CAPTURE(BM_EnvStep, paper_small_5x5_2uav, "paper-small");
BENCHMARK_CAPTURE(BM_EnvStep, paper_large_15x15_5uav, "paper-large");
BENCHMARK_CAPTURE(BM_EnvStepFullMerge, paper_large_15x15_5uav, "paper-large");
BENCHMARK_CAPTURE(BM_EnvStepEncodeLocal, paper_small_5x5_2uav, "paper-small");
BENCHMARK_CAPTURE(BM_EnvStepEncodeLocal, paper_large_15x15_5uav, "paper-large");
BENCHMARK_CAPTURE(BM_EncodeLocal, 5x5, "paper-small");
BENCHMARK_CAPTURE(BM_EncodeLocal, 15x15, "paper-large");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, 5x5, "paper-small");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, 15x15, "paper-large");
BENCHMARK_CAPTURE(BM_EnvStep, ar0205sr_220x220_32uav, "ar0205sr-32");
BENCHMARK_CAPTURE(BM_EnvStepFullMerge, ar0205sr_220x220_32uav, "ar0205sr-32");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, ar0205sr_220x220_32uav, "ar0205sr-32");
BENCHMARK_CAPTURE(BM_EncodeWindowMission, 15x15, "paper-large");
BENCHMARK_CAPTURE(BM_EncodeWindowMission, rooms_64x64_32uav, "rooms-64");
BENCHMARK_CAPTURE(BM_EncodeWindowMission, ar0205sr_220x220_32uav, "ar0205sr-32");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, rooms_32x32_32uav, "rooms-32");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, rooms_64x64_32uav, "rooms-64");
BENCHMARK_CAPTURE(BM_EncodeLocalWindow, rooms_128x128_32uav, "rooms-128");
BENCHMARK_CAPTURE(BM_EncodeGlobal, 5x5_2uav, "paper-small");
BENCHMARK_CAPTURE(BM_EncodeGlobal, 15x15_5uav, "paper-large");

}  // namespace

int main(int argc, char** argv) { return sert::bench::RunBenchmarks(argc, argv); }
