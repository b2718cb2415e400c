// Episode rollouts, traces and summaries (see rollout.h).
#include "sert/planners/rollout.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "sert/core/rng.h"
#include "sert/core/stats.h"
#include "sert/planners/lower_bound.h"

namespace sert::planners {

namespace {
// Stream of the policy's seed within an episode seed; the environment uses streams 1 and 2.
constexpr uint64_t kPolicyStream = 0x706f6c696379ULL;  // "policy"
}  // namespace

uint64_t EpisodeSeed(uint64_t run_seed, int episode) {
  return DeriveSeed(run_seed, static_cast<uint64_t>(episode));
}

uint64_t PolicySeed(uint64_t episode_seed) { return DeriveSeed(episode_seed, kPolicyStream); }

EpisodeMetrics RunEpisode(world::Env& env, world::Policy& policy, uint64_t seed, TraceSink* trace) {
  env.Reset(seed);
  policy.BeginEpisode(env, PolicySeed(seed));
  while (!env.done()) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (env.alive(i)) env.Choose(i, policy.Act(env, i));
    }
    env.Step();
    policy.EndStep(env);
    if (trace != nullptr) trace->OnStep(env);
  }
  RecordLowerBound(env);
  return env.metrics();
}

void RecordLowerBound(world::Env& env) {
  EpisodeMetrics m;
  m.coverage_time_s = env.metrics().coverage_time_s;
  AddLowerBound(env, m);
  env.RecordLowerBound(m.lb_steps, m.lb_s, m.lb_gap);
}

void AddLowerBound(const world::Env& env, EpisodeMetrics& m) {
  const CoverageBound lb = CoverageLowerBound(env.truth(), env.starts(), env.num_uavs());
  m.lb_steps = lb.steps;
  m.lb_s = lb.steps * env.world().dt_s();
  m.lb_gap = LowerBoundGap(m.coverage_time_s, m.lb_s);
}

std::vector<EpisodeMetrics> RunEpisodes(
    world::Env& env, world::Policy& policy, uint64_t run_seed, int episodes, TraceSink* trace,
    const std::function<void(int, const EpisodeMetrics&)>& on_episode) {
  std::vector<EpisodeMetrics> out;
  out.reserve(static_cast<size_t>(std::max(episodes, 0)));
  for (int k = 0; k < episodes; ++k) {
    if (trace != nullptr) trace->set_episode(k);
    out.push_back(RunEpisode(env, policy, EpisodeSeed(run_seed, k), trace));
    if (on_episode) on_episode(k, out.back());
  }
  return out;
}

nlohmann::json Summarize(const std::vector<EpisodeMetrics>& episodes) {
  // Column order of the first episode; names that appear later are appended.
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> values;
  for (const EpisodeMetrics& m : episodes) {
    for (const auto& [name, v] : world::ScalarMetrics(m)) {
      auto [it, inserted] = values.try_emplace(name);
      if (inserted) names.push_back(name);
      it->second.push_back(v);
    }
  }
  nlohmann::json metrics = nlohmann::json::object();
  for (const std::string& name : names) {
    const SampleStats s = Describe(values[name]);
    metrics[name] = {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
  }
  auto mean_of = [&](const char* name) {
    return metrics.contains(name) ? metrics[name]["mean"].get<double>() : 0.0;
  };
  nlohmann::json out;
  out["episodes"] = episodes.size();
  out["success_rate"] = mean_of("success");
  out["mean_lb_gap"] = mean_of("lb_gap");
  out["metrics"] = std::move(metrics);
  return out;
}

}  // namespace sert::planners
