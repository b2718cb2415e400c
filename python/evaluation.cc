// sert.evaluate's engine (see evaluation.h; apps/sert/cmd_simulate.cc and cmd_eval.cc are
// the command-line twins).
#include "evaluation.h"

#include <memory>
#include <utility>

#include "scenario_source.h"
#include "sert/core/error.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/learned_lookahead.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/train/eval_policy.h"
#include "sert/train/evaluate.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"
#include "sert/world/env.h"

namespace sert::py {

namespace {

void AddRow(MetricsColumns& out, int k, uint64_t run_seed,
            const std::vector<std::pair<std::string, double>>& scalars) {
  if (out.names.empty()) {
    for (const auto& [name, v] : scalars) out.names.push_back(name);
    out.values.resize(out.names.size());
  }
  out.episode.push_back(k);
  out.seed.push_back(planners::EpisodeSeed(run_seed, k));
  for (size_t c = 0; c < scalars.size() && c < out.values.size(); ++c)
    out.values[c].push_back(scalars[c].second);
}

MetricsColumns EvaluatePlanner(const EvaluateRequest& req) {
  const Scenario sc = LoadScenario(req.preset, req.scenario_file, req.overrides);
  auto policy = planners::MakePlanner(req.planner, *sc.world);
  world::Env env(sc.world);
  MetricsColumns out;
  planners::RunEpisodes(env, *policy, req.seed, req.episodes, nullptr,
                        [&](int k, const world::EpisodeMetrics& m) {
                          AddRow(out, k, req.seed, world::ScalarMetrics(m));
                        });
  return out;
}

MetricsColumns EvaluateRun(const EvaluateRequest& req) {
  const bool own = req.preset.empty() && req.scenario_file.empty();
  const Scenario sc = own ? LoadRunScenario(req.run, req.overrides)
                          : LoadScenario(req.preset, req.scenario_file, req.overrides);
  const int fleet = sc.world->num_uavs();
  const std::string member = train::RunForFleet(req.run, fleet);
  const train::RunConfig run_cfg = train::ReadRunConfig(member);
  const train::EvalAlgo resolved = train::ResolveEvalAlgo(req.algo, run_cfg.learner.algo, "algo");
  const std::string& algo = resolved.name;
  const bool plus = resolved.plus;
  train::CheckMovePriorOption(req.move_prior, run_cfg, member, "move_prior =");
  const auto policy = train::MakeEvalPolicy(req.run, member, run_cfg, sc.config, sc.base_dir,
                                            *sc.world, plus, req.loop_guard, algo, req.move_prior);
  std::unique_ptr<fault::LookaheadPolicy> lookahead;
  if (req.lookahead > 0)
    lookahead = std::make_unique<fault::LookaheadPolicy>(*policy, req.lookahead);
  world::Policy& flown = lookahead ? static_cast<world::Policy&>(*lookahead) : *policy;
  world::Env env(sc.world);
  MetricsColumns out;
  fault::RunFaultEpisodes(env, flown, plus ? policy.get() : nullptr, req.seed, req.episodes,
                          nullptr, [&](int k, const fault::FaultEpisode& e) {
                            auto scalars = world::ScalarMetrics(e.metrics);
                            for (auto& f : fault::FaultScalars(e.faults))
                              scalars.push_back(std::move(f));
                            AddRow(out, k, req.seed, scalars);
                          });
  return out;
}

}  // namespace

MetricsColumns Evaluate(const EvaluateRequest& req) {
  if (req.planner.empty() == req.run.empty()) {
    ThrowInput("evaluate: give exactly one of planner (a name) and run (a run directory)");
  }
  if (req.episodes < 1 || req.episodes > 100'000'000) {
    ThrowInput("episodes = {}: expected 1..100000000", req.episodes);
  }
  if (!req.planner.empty()) {
    if (!req.algo.empty()) ThrowInput("evaluate: algo applies to a run, not to a planner");
    if (req.loop_guard) ThrowInput("evaluate: loop_guard applies to a run, not to a planner");
    if (req.lookahead != 0) ThrowInput("evaluate: lookahead applies to a run, not to a planner");
    if (req.move_prior) ThrowInput("evaluate: move_prior applies to a run, not to a planner");
    return EvaluatePlanner(req);
  }
  return EvaluateRun(req);
}

}  // namespace sert::py
