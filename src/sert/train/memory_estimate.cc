// Memory estimate of a run (see memory_estimate.h).
#include "sert/train/memory_estimate.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "sert/core/error.h"
#include "sert/replay/transition_store.h"
#include "sert/world/observation.h"

namespace sert::train {

namespace {

constexpr double kFloat = 4;
constexpr int kActions = 4;

std::string Gib(double bytes) { return fmt::format("{:.1f} GiB", bytes / (1024.0 * 1024 * 1024)); }

}  // namespace

MemoryEstimate EstimateMemory(const RunConfig& cfg, const world::World& world, bool with_replay,
                              bool with_mixer) {
  const auto& lc = cfg.learner;
  const agents::Algo algo = agents::ParseChoices(lc).algo;
  const double n = world.num_uavs();
  const double in = world::LocalObsSize(world.rows(), world.cols(), lc.Frame());
  const double state =
      world::GlobalObsSize(world.rows(), world.cols(), world.num_uavs(), lc.State());
  const double batch = lc.batch_size;
  const double union_cols = (n + 1) * batch;

  // One UAV's network: Σ (fan_in + 1) · fan_out over in → hidden... → 4.
  double params = 0;
  double widths = 0;  // Σ layer outputs (activations per column)
  double fan_in = in;
  std::vector<double> outs(lc.hidden.begin(), lc.hidden.end());
  outs.push_back(kActions);
  for (const double out : outs) {
    params += (fan_in + 1) * out;
    widths += out;
    fan_in = out;
  }
  MemoryEstimate e;
  // Online values and gradients, target values, Adam's m and v, a staging copy on load, and
  // with learner.policy_average the averaged weights.
  const double average = lc.policy_average > 0 ? 1 : 0;
  e.networks_bytes = n * params * (6 + average) * kFloat;
  // Inputs and per-layer pre-activations, activations and gradients over the widest batch
  // (the union of next states for the targets, 3B for similarity candidates).
  const double cols = std::max(union_cols, 3 * batch);
  e.activations_bytes = n * cols * (2 * in + 3 * widths) * 2 * kFloat;

  if (algo != agents::Algo::kMadqn && with_mixer) {
    const double h = algo == agents::Algo::kSert ? lc.mixer_hidden : lc.qmix_embed;
    // Hypernetwork: state → hidden → weights of the N-input mixing layer and its bias.
    const double mixer_params = (state + 1) * h + (h + 1) * (n + 2) * h;
    const double copies = algo == agents::Algo::kSert ? n + 3 : 2;  // online, target, copies
    e.networks_bytes += mixer_params * (copies + 4 + average) * kFloat;
    // Per column: the state, the hidden layer and the generated weights, forward and back;
    // per-UAV weights run the hypernetwork once per UAV slot.
    e.activations_bytes += lc.mixer_per_uav ? union_cols * n * (state + 2 * h + 1) * 3 * kFloat
                                            : union_cols * (state + h * (n + 3)) * 3 * kFloat;
  }
  if (with_replay) {
    // train.grid_sides: the replay holds the largest side's grid.
    const auto& sides = cfg.train.grid_sides;
    const int rows = sides.empty() ? world.rows() : *std::max_element(sides.begin(), sides.end());
    const int cols = sides.empty() ? world.cols() : rows;
    e.replay_bytes = static_cast<double>(cfg.replay.capacity) *
                     static_cast<double>(replay::TransitionStore::BytesPerTransition(
                         rows, cols, world.num_uavs(), false, !sides.empty(), lc.Frame().Idle()));
  }
  return e;
}

double MachineMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  double total = 0;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    double kib = 0;
    ss >> key >> kib;
    if (key == "MemTotal:" || key == "SwapTotal:") total += kib * 1024;
  }
  return total;
}

void CheckMemoryFits(const RunConfig& cfg, const world::World& world, bool with_replay,
                     double limit_bytes, bool with_mixer) {
  const double limit = limit_bytes >= 0 ? limit_bytes : MachineMemoryBytes();
  if (limit <= 0) return;
  const MemoryEstimate e = EstimateMemory(cfg, world, with_replay, with_mixer);
  if (e.total() <= limit) return;
  std::string hidden;
  for (const int h : cfg.learner.hidden) hidden += (hidden.empty() ? "" : ", ") + std::to_string(h);
  ThrowInput(
      "config error: this run needs about {} of memory and the machine has {} (networks {}: "
      "learner.hidden = [{}], learner.mixer_hidden = {}; batch buffers {}: learner.batch_size = "
      "{}; replay {}: replay.capacity = {}); make them smaller",
      Gib(e.total()), Gib(limit), Gib(e.networks_bytes), hidden, cfg.learner.mixer_hidden,
      Gib(e.activations_bytes), cfg.learner.batch_size, Gib(e.replay_bytes), cfg.replay.capacity);
}

}  // namespace sert::train
