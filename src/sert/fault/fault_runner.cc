// Episodes under faults: the UGV hook, the return rule and the fault metrics (see
// fault_runner.h).
#include "sert/fault/fault_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "sert/core/stats.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/return_path.h"

namespace sert::fault {

namespace {

bool AnyFault(const world::Env& env) {
  for (int i = 0; i < env.num_uavs(); ++i) {
    if (!env.alive(i) || !env.UgvHears(i)) return true;
  }
  return false;
}

double Fraction(const world::Env& env) {
  const int total = env.metrics().cells_to_cover;
  return total > 0 ? static_cast<double>(env.covered_count()) / total : 1.0;
}

}  // namespace

FaultEpisode RunFaultEpisode(world::Env& env, world::Policy& policy, UgvHook* ugv, uint64_t seed,
                             planners::TraceSink* trace) {
  env.Reset(seed);
  policy.BeginEpisode(env, planners::PolicySeed(seed));
  const int n = env.num_uavs();
  const double max_loss_s = env.world().config().faults.max_loss_s;
  const double dt = env.world().dt_s();
  ReturnPlanner home(env.rows(), env.cols());
  std::array<uint8_t, world::kMaxUavs> returning{};
  std::array<int, world::kMaxUavs> lost_steps{};
  FaultMetrics fm;
  auto note_first_fault = [&] {
    if (fm.first_fault_step < 0 && AnyFault(env)) {
      fm.first_fault_step = env.step();
      fm.coverage_at_first_fault = Fraction(env);
    }
  };
  note_first_fault();
  while (!env.done()) {
    for (int i = 0; i < n; ++i) {
      if (!env.alive(i)) continue;
      std::optional<world::Move> move;
      if (returning[static_cast<size_t>(i)] != 0) {
        move = home.NextMove(env.cdm(i), env.pos(i), env.ugv_cell());
      }
      // Without a known way home (walled in by what it knows) the UAV flies its policy.
      env.Choose(i, move ? *move : policy.Act(env, i));
    }
    if (ugv != nullptr) ugv->BeforeStep(env, returning.data());
    env.Step();
    policy.EndStep(env);
    if (trace != nullptr) trace->OnStep(env);
    for (int i = 0; i < n && !env.done(); ++i) {
      const auto u = static_cast<size_t>(i);
      if (!env.alive(i)) continue;
      lost_steps[u] = env.UgvHears(i) ? 0 : lost_steps[u] + 1;
      if (max_loss_s > 0 && returning[u] == 0 && lost_steps[u] * dt > max_loss_s) returning[u] = 1;
      if (returning[u] != 0 && env.AtUgv(env.pos(i))) {
        env.Retire(i);
        ++fm.uavs_returned;
        if (trace != nullptr) trace->OnReturn(env, i);
      }
    }
    note_first_fault();
  }
  FaultEpisode out;
  planners::RecordLowerBound(env);
  const world::EpisodeMetrics& m = env.metrics();
  out.metrics = m;
  for (int s : m.steps_disconnected) fm.steps_disconnected += s;
  if (ugv != nullptr) {
    const PredictionStats p = ugv->prediction_stats();
    fm.predicted_cells = p.predicted_cells;
    fm.wrong_predictions = p.wrong_predictions;
  }
  if (fm.first_fault_step >= 0) {
    fm.coverage_after_faults = std::max(0.0, m.covered_fraction - fm.coverage_at_first_fault);
  } else {
    fm.coverage_at_first_fault = m.covered_fraction;
  }
  fm.networks.assign(static_cast<size_t>(n), 0);
  fm.network_slot.assign(static_cast<size_t>(n), -1);
  if (const auto* ft = dynamic_cast<const FaultTolerantPolicy*>(&policy)) {
    for (int i = 0; i < n; ++i) {
      fm.networks[static_cast<size_t>(i)] = ft->networks_flown(i).fleet;
      fm.network_slot[static_cast<size_t>(i)] = ft->networks_flown(i).slot;
    }
    fm.loop_guard_overrides = ft->loop_guard_overrides();
  }
  out.faults = std::move(fm);
  return out;
}

std::vector<FaultEpisode> RunFaultEpisodes(
    world::Env& env, world::Policy& policy, UgvHook* ugv, uint64_t run_seed, int episodes,
    planners::TraceSink* trace, const std::function<void(int, const FaultEpisode&)>& on_episode) {
  std::vector<FaultEpisode> out;
  out.reserve(static_cast<size_t>(std::max(episodes, 0)));
  for (int k = 0; k < episodes; ++k) {
    if (trace != nullptr) trace->set_episode(k);
    out.push_back(RunFaultEpisode(env, policy, ugv, planners::EpisodeSeed(run_seed, k), trace));
    if (on_episode) on_episode(k, out.back());
  }
  return out;
}

std::vector<std::pair<std::string, double>> FaultScalars(const FaultMetrics& m) {
  std::vector<std::pair<std::string, double>> out = {
      {"steps_disconnected", m.steps_disconnected},
      {"predicted_cells", m.predicted_cells},
      {"wrong_predictions", m.wrong_predictions},
      {"uavs_returned", m.uavs_returned},
      {"first_fault_step", m.first_fault_step},
      {"coverage_at_first_fault", m.coverage_at_first_fault},
      {"coverage_after_faults", m.coverage_after_faults},
      {"loop_guard_overrides", m.loop_guard_overrides},
  };
  for (size_t i = 0; i < m.networks.size(); ++i) {
    out.emplace_back(fmt::format("networks_uav{}", i), m.networks[i]);
    out.emplace_back(fmt::format("network_slot_uav{}", i), m.network_slot[i]);
  }
  return out;
}

nlohmann::json SummarizeFaults(const std::vector<FaultEpisode>& episodes) {
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> values;
  for (const FaultEpisode& e : episodes) {
    for (const auto& [name, v] : FaultScalars(e.faults)) {
      auto [it, inserted] = values.try_emplace(name);
      if (inserted) names.push_back(name);
      it->second.push_back(v);
    }
  }
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& name : names) {
    const SampleStats s = Describe(values[name]);
    out[name] = {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
  }
  return out;
}

}  // namespace sert::fault
