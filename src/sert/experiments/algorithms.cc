// Algorithm names and their evaluation modes (see algorithms.h).
#include "sert/experiments/algorithms.h"

#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/train/eval_policy.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"

namespace sert::experiments {

const std::vector<std::string>& AlgorithmNames() {
  static const std::vector<std::string> kNames = {"sert-dqn",
                                                  "sert-dqn-shared",
                                                  "sert-dqn-independent",
                                                  "sert-dqn+",
                                                  "sert-dqn-guard",
                                                  "sert-dqn+guard",
                                                  "madqn",
                                                  "qmix",
                                                  "vdn",
                                                  "greedy",
                                                  "rollout",
                                                  "rollout-latency",
                                                  "boustrophedon"};
  return kNames;
}

AlgoMode ModeOf(const std::string& name) {
  AlgoMode m;
  m.name = name;
  auto learned = [&](const char* algo, const char* sampler) {
    m.kind = EvalKind::kLearned;
    m.learner_algo = algo;
    m.sampler = sampler;
    return m;
  };
  if (name == "sert-dqn") return learned("sert-dqn", "similarity");
  if (name == "sert-dqn-shared") return learned("sert-dqn", "shared_uniform");
  if (name == "sert-dqn-independent") return learned("sert-dqn", "independent");
  if (name == "madqn") return learned("madqn", "independent");
  if (name == "qmix") return learned("qmix", "similarity");
  if (name == "vdn") return learned("vdn", "similarity");
  if (name == "sert-dqn-guard") {
    learned("sert-dqn", "similarity");
    m.loop_guard = true;
    return m;
  }
  if (name == "sert-dqn+" || name == "sert-dqn+guard") {
    learned("sert-dqn", "similarity");
    m.kind = EvalKind::kFaultTolerant;
    m.loop_guard = name == "sert-dqn+guard";
    return m;
  }
  if (name == "greedy" || name == "rollout" || name == "rollout-latency" ||
      name == "boustrophedon") {
    m.kind = EvalKind::kPlanner;
    m.planner = name;
    return m;
  }
  std::string known;
  for (const auto& n : AlgorithmNames()) known += (known.empty() ? "" : ", ") + n;
  ThrowInput("unknown algorithm '{}' (known: {})", name, known);
}

std::vector<std::string> TrainOverrides(const AlgoMode& mode) {
  if (mode.kind == EvalKind::kPlanner) return {};
  return {"learner.algo=\"" + mode.learner_algo + "\"", "replay.sampler=\"" + mode.sampler + "\""};
}

Evaluator::Evaluator(const AlgoMode& mode, const std::string& run_dir,
                     const world::ScenarioConfig& scenario, const world::World& world) {
  if (!mode.available) ThrowInput("algorithm '{}' cannot run: {}", mode.name, mode.missing);
  if (mode.kind == EvalKind::kPlanner) {
    policy_ = planners::MakePlanner(mode.planner, world);
    return;
  }
  const int fleet = world.num_uavs();
  const std::string member = TrainedRunFor(run_dir, fleet);
  const train::RunConfig run_cfg = train::ReadRunConfig(member);
  if (run_cfg.learner.algo != mode.learner_algo) {
    ThrowInput("run '{}' trained learner.algo = \"{}\"; algorithm '{}' needs \"{}\"", member,
               run_cfg.learner.algo, mode.name, mode.learner_algo);
  }
  const bool plus = mode.kind == EvalKind::kFaultTolerant;
  auto policy = train::MakeEvalPolicy(run_dir, member, run_cfg, scenario, "", world, plus,
                                      mode.loop_guard, mode.name);
  if (plus) hook_ = policy.get();
  policy_ = std::move(policy);
}

Evaluator::~Evaluator() = default;

Evaluator::Episode Evaluator::Run(world::Env& env, uint64_t seed, planners::TraceSink* trace) {
  fault::FaultEpisode e = fault::RunFaultEpisode(env, *policy_, hook_, seed, trace);
  return Episode{std::move(e.metrics), fault::FaultScalars(e.faults)};
}

std::string Evaluator::TrainedRunFor(const std::string& run_dir, int fleet) {
  return train::RunForFleet(run_dir, fleet);
}

}  // namespace sert::experiments
