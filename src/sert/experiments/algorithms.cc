// Algorithm names and their evaluation modes (see algorithms.h).
#include "sert/experiments/algorithms.h"

#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/train/evaluate.h"

namespace sert::experiments {

const std::vector<std::string>& AlgorithmNames() {
  static const std::vector<std::string> kNames = {
      "sert-dqn", "sert-dqn-shared", "sert-dqn-independent", "sert-dqn+", "madqn", "qmix",
      "vdn",      "greedy"};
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
  if (name == "sert-dqn+") {
    learned("sert-dqn", "similarity");
    m.kind = EvalKind::kFaultTolerant;
    // The SERT-DQN+ execution layer (src/sert/fault, DESIGN.md §5) is not in this build.
    m.available = false;
    m.missing = "the SERT-DQN+ fault layer (src/sert/fault) is not built yet";
    return m;
  }
  if (name == "greedy") {
    m.kind = EvalKind::kPlanner;
    m.planner = "greedy";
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

std::unique_ptr<world::Policy> MakeEvalPolicy(const AlgoMode& mode, const std::string& run_dir,
                                              const train::RunConfig& run_cfg,
                                              const world::World& world) {
  if (!mode.available) ThrowInput("algorithm '{}' cannot run: {}", mode.name, mode.missing);
  switch (mode.kind) {
    case EvalKind::kPlanner:
      return planners::MakePlanner(mode.planner, world);
    case EvalKind::kLearned:
    case EvalKind::kFaultTolerant:
      break;
  }
  auto learner = train::LoadTrainedLearner(run_dir, run_cfg, world);
  return std::make_unique<train::LearnedPolicy>(learner, mode.name);
}

}  // namespace sert::experiments
