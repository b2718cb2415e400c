// Speed of the online planners: CPU per env step of whole episodes flown by greedy and by the
// rollout planner (greedy_rollout.h), on paper-small (5 x 5, 2 UAVs) and paper-large (15 x 15, 5
// UAVs). The rollout planner is strong-dagger's teacher: it is asked for every alive UAV's move at
// every training step, so its cost per step is most of that preset's cost on paper-large
// (train_bench's teacher_ms).
// Beside them, the committed models/paper-large network flown alone and under the UGV's
// lookahead over it (fault/learned_lookahead.h), simulated to the end and truncated at 20 steps.
// Each iteration is one episode, seeds EpisodeSeed(1, k) in turn, the same in every run;
// counters: time per env step, and the mean steps per episode (a check that the runs compared
// fly the same episodes).
#include <benchmark/benchmark.h>

#include <memory>

#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/learned_lookahead.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"
#include "sert/world/presets.h"
#include "sert/train/evaluate.h"
#include "sert/train/trainer.h"
#include "sert/world/world.h"
#include "bench_main.h"

namespace {

void Episodes(benchmark::State& state, const std::shared_ptr<const sert::world::World>& world,
              sert::world::Policy& policy) {
  sert::world::Env env(world);
  int episode = 0;
  double steps = 0;
  for (auto _ : state) {
    const auto m =
        sert::planners::RunEpisode(env, policy, sert::planners::EpisodeSeed(1, episode++));
    steps += env.step();
    benchmark::DoNotOptimize(m);
  }
  state.counters["time_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["steps_per_episode"] = steps / static_cast<double>(episode);
}

void BM_PlannerEpisode(benchmark::State& state, const char* preset, const char* planner) {
  const auto world = sert::world::World::Make(sert::world::PresetScenario(preset));
  auto policy = sert::planners::MakePlanner(planner, *world);
  Episodes(state, world, *policy);
}

// models/paper-large on paper-large; `horizon` 0: the network alone.
void BM_LearnedEpisode(benchmark::State& state, int horizon) {
  const auto world = sert::world::World::Make(sert::world::PresetScenario("paper-large"));
  const std::string run = SERT_MODELS_DIR "/paper-large";
  auto learner = sert::train::LoadTrainedLearner(run, sert::train::ReadRunConfig(run), *world);
  sert::fault::FaultTolerantPolicy network(learner, {}, sert::fault::ExecutionMode::kStale,
                                           "sert-dqn");
  if (horizon == 0) {
    Episodes(state, world, network);
    return;
  }
  sert::fault::LookaheadPolicy lookahead(network, horizon);
  Episodes(state, world, lookahead);
}

}  // namespace

BENCHMARK_CAPTURE(BM_PlannerEpisode, small_greedy, "paper-small", "greedy")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlannerEpisode, small_rollout, "paper-small", "rollout")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlannerEpisode, large_greedy, "paper-large", "greedy")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlannerEpisode, large_rollout, "paper-large", "rollout")
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_LearnedEpisode, large_learned, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LearnedEpisode, large_lookahead_20, 20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LearnedEpisode, large_lookahead_full,
                  sert::fault::LookaheadPolicy::kMaxHorizon)
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) { return sert::bench::RunBenchmarks(argc, argv); }
