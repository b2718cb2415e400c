// Speed of the nn layer on the SERT workload (DESIGN.md §4): one full training step of the
// primary Q-network (paper Table 1: MLP in → 128 → 64 → 4, batch 64) and the SERT mixer's
// forward + backward. The goals: ≤ 150 µs per step at in = 125 (5 planes of a 5×5 grid) and
// ≤ 900 µs at in = 1125 (15×15), single thread, and ≥ 4× faster than the same step in PyTorch
// (bench/torch_primary_step.py). The time per iteration is the time per step; with
// --benchmark_repetitions (scripts/run-bench passes 5) the median and the minimum are reported.
//
//   BM_PrimaryTrainStep/IN       target forward on next states, max, TD target, online
//                                forward, gather, MSE, scatter, backward, Adam (sparse
//                                first layer on auto, as trained)
//   BM_PrimaryTrainStepDense/IN  the same with the sparse path off, to show what it buys
//   BM_SertMixerStep/N/G         hypernetwork S → 256 → 256 → N, S = (N + 2)·G² + 1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "sert/core/rng.h"
#include "sert/nn/adam.h"
#include "sert/nn/loss.h"
#include "sert/nn/mixers.h"
#include "sert/nn/mlp.h"
#include "bench_main.h"

namespace sert::nn {
namespace {

constexpr int kBatch = 64;
constexpr int kActions = 4;
constexpr int kBatches = 8;  // distinct batches cycled through, so patterns vary

// The machine is shared: the fastest repetition is the best estimate of an undisturbed step,
// reported beside Google Benchmark's mean and median.
double Min(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// A cell chosen uniformly; `plane` gets a one there.
void SetRandomCell(Eigen::Ref<Vector> plane, Rng& rng) {
  plane(rng.UniformInt(static_cast<uint32_t>(plane.size()))) = 1.0f;
}

// Local observations (DESIGN.md §3): own position (one-hot), two other UAVs, one chosen
// target, covered cells (share drawn per sample from 2 % to 60 %) and obstacles (3 %).
Matrix LocalStates(int grid, Rng& rng) {
  const int cells = grid * grid;
  Matrix x = Matrix::Zero(5 * cells, kBatch);  // [5·G², B]
  for (int b = 0; b < kBatch; ++b) {
    auto col = x.col(b);
    SetRandomCell(col.segment(0, cells), rng);
    for (int k = 0; k < 2; ++k) SetRandomCell(col.segment(cells, cells), rng);
    SetRandomCell(col.segment(2 * cells, cells), rng);
    const double covered = 0.02 + 0.58 * rng.Uniform();
    for (int c = 0; c < cells; ++c) {
      if (rng.Bernoulli(covered)) col(3 * cells + c) = 1.0f;
      if (rng.Bernoulli(0.03)) col(4 * cells + c) = 1.0f;
    }
  }
  return x;
}

// Global states: one position plane per UAV, merged covered and obstacle planes, time left.
Matrix GlobalStates(int agents, int grid, Rng& rng) {
  const int cells = grid * grid;
  Matrix s = Matrix::Zero((agents + 2) * cells + 1, kBatch);  // [S, B]
  for (int b = 0; b < kBatch; ++b) {
    auto col = s.col(b);
    for (int i = 0; i < agents; ++i) SetRandomCell(col.segment(i * cells, cells), rng);
    const double covered = 0.02 + 0.58 * rng.Uniform();
    for (int c = 0; c < cells; ++c) {
      if (rng.Bernoulli(covered)) col(agents * cells + c) = 1.0f;
      if (rng.Bernoulli(0.03)) col((agents + 1) * cells + c) = 1.0f;
    }
    col(s.rows() - 1) = static_cast<float>(rng.Uniform());
  }
  return s;
}

void PrimaryTrainStep(benchmark::State& state, SparseInput sparse) {
  const int in = static_cast<int>(state.range(0));
  const int grid = in == 125 ? 5 : in == 1125 ? 15 : 0;
  if (grid == 0) {
    state.SkipWithError("in must be 125 or 1125 (5 planes of a 5×5 or 15×15 grid)");
    return;
  }
  ParamStore online_params, target_params;
  Mlp online(online_params, "q", {in, 128, 64, kActions}, kBatch, 1, {.sparse_input = sparse});
  Mlp target(target_params, "q", {in, 128, 64, kActions}, kBatch, 1, {.sparse_input = sparse});
  HardUpdate(online_params, target_params);
  Adam adam(online_params, {.lr = 5e-4f});

  Rng rng(2);
  std::vector<Matrix> states, next_states;
  std::vector<std::vector<int32_t>> actions(kBatches, std::vector<int32_t>(kBatch));
  std::vector<std::vector<float>> rewards(kBatches, std::vector<float>(kBatch));
  double ones = 0;
  for (int k = 0; k < kBatches; ++k) {
    states.push_back(LocalStates(grid, rng));
    next_states.push_back(LocalStates(grid, rng));
    ones += states.back().sum();
    for (int b = 0; b < kBatch; ++b) {
      actions[k][b] = static_cast<int32_t>(rng.UniformInt(kActions));
      rewards[k][b] = rng.Bernoulli(0.5) ? 1.0f : -0.5f;
    }
  }
  std::vector<float> next_max(kBatch), y(kBatch), taken(kBatch), dq(kBatch);
  Matrix d_out(kActions, kBatch);
  const float gamma = 0.99f;

  int k = 0;
  for (auto _ : state) {
    MaxOverActions(target.Forward(next_states[k]), next_max);
    for (int b = 0; b < kBatch; ++b) y[b] = rewards[k][b] + gamma * next_max[b];
    online_params.ZeroGrad();
    GatherActions(online.Forward(states[k]), actions[k], taken);
    benchmark::DoNotOptimize(MseLoss(taken, y, dq));
    ScatterActions(dq, actions[k], d_out);
    online.Backward(d_out);
    adam.Step();
    k = (k + 1) % kBatches;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["density"] = ones / (static_cast<double>(kBatches) * in * kBatch);
  state.counters["sparse"] = online.Layer(0).LastForwardSparse() ? 1 : 0;
}

void BM_PrimaryTrainStep(benchmark::State& state) { PrimaryTrainStep(state, SparseInput::kAuto); }
void BM_PrimaryTrainStepDense(benchmark::State& state) {
  PrimaryTrainStep(state, SparseInput::kOff);
}
BENCHMARK(BM_PrimaryTrainStep)
    ->Arg(125)
    ->Arg(1125)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Min);
BENCHMARK(BM_PrimaryTrainStepDense)
    ->Arg(125)
    ->Arg(1125)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Min);

void BM_SertMixerStep(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const int grid = static_cast<int>(state.range(1));
  const int s = (agents + 2) * grid * grid + 1;
  ParamStore params;
  SertMixer mixer(params, "mix", agents, s, kBatch, 3);
  Rng rng(4);
  std::vector<Matrix> states, qs;
  for (int k = 0; k < kBatches; ++k) {
    states.push_back(GlobalStates(agents, grid, rng));
    Matrix q(agents, kBatch);
    for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = 2 * rng.UniformFloat() - 1;
    qs.push_back(q);
  }
  Matrix g = Matrix::Constant(1, kBatch, 1.0f / kBatch);
  int k = 0;
  for (auto _ : state) {
    params.ZeroGrad();
    benchmark::DoNotOptimize(mixer.Forward(qs[k], states[k]).data());
    benchmark::DoNotOptimize(mixer.Backward(g).data());
    k = (k + 1) % kBatches;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["S"] = s;
}
BENCHMARK(BM_SertMixerStep)
    ->Args({2, 5})
    ->Args({5, 5})
    ->Args({2, 15})
    ->Args({5, 15})
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", Min);

}  // namespace
}  // namespace sert::nn

int main(int argc, char** argv) { return sert::bench::RunBenchmarks(argc, argv); }
