// Episode rollouts for any Policy (world/policy.h): the runner of DESIGN.md §1 for planners
// and learned policies alike, feeding the per-step trace (trace.h), and the summary over many
// episodes.
//
// One step of a rollout: every alive UAV in index order gets policy.Act and env.Choose (so
// UAV i sees the targets of UAVs j < i), then env.Step and policy.EndStep. After the episode
// the coverage lower bound (lower_bound.h) is added to the metrics.
//
// Seeds: episode k of a run with seed S resets the environment with EpisodeSeed(S, k); the
// policy's own random choices come from PolicySeed(episode seed), a separate stream.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sert/planners/trace.h"
#include "sert/world/env.h"
#include "sert/world/metrics.h"
#include "sert/world/policy.h"

namespace sert::planners {

using world::EpisodeMetrics;

uint64_t EpisodeSeed(uint64_t run_seed, int episode);
uint64_t PolicySeed(uint64_t episode_seed);

// Fills lb_steps, lb_s and lb_gap of `m` for the episode `env` just ran (lower_bound.h).
void AddLowerBound(const world::Env& env, EpisodeMetrics& m);
// The same, recorded in the env's own metrics (Env::RecordLowerBound).
void RecordLowerBound(world::Env& env);

// Runs one episode: env.Reset(seed), policy.BeginEpisode(env, PolicySeed(seed)), steps until
// env.done(). Returns the metrics with the lower bound filled in (also stored in the env).
EpisodeMetrics RunEpisode(world::Env& env, world::Policy& policy, uint64_t seed,
                          TraceSink* trace = nullptr);

// Runs `episodes` episodes with EpisodeSeed(run_seed, k); `on_episode(k, metrics)` is called
// after each one (progress display).
std::vector<EpisodeMetrics> RunEpisodes(
    world::Env& env, world::Policy& policy, uint64_t run_seed, int episodes,
    TraceSink* trace = nullptr,
    const std::function<void(int, const EpisodeMetrics&)>& on_episode = {});

// Summary over episodes: {"episodes", "success_rate", "mean_lb_gap", "metrics": {name:
// {"mean", "std", "min", "max"}}} for every scalar of world::ScalarMetrics. `std` is the
// sample standard deviation (0 for a single episode).
nlohmann::json Summarize(const std::vector<EpisodeMetrics>& episodes);

}  // namespace sert::planners
