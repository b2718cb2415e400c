// The evaluation policy of a trained run (see eval_policy.h).
#include "sert/train/eval_policy.h"

#include "sert/core/error.h"
#include "sert/train/evaluate.h"
#include "sert/train/policy_bank_run.h"

namespace sert::train {

EvalAlgo ResolveEvalAlgo(const std::string& requested, const std::string& run_algo,
                         std::string_view option) {
  EvalAlgo a;
  a.name = requested.empty() ? run_algo : requested;
  a.plus = a.name == "sert-dqn+";
  if (!a.plus && a.name != run_algo) {
    ThrowInput(
        "{} {} does not match the run's learner.algo = \"{}\" (a run evaluates its own "
        "algorithm, or sert-dqn+ for a sert-dqn run)",
        option, a.name, run_algo);
  }
  return a;
}

void CheckMovePriorOption(std::optional<double> move_prior, const RunConfig& member_cfg,
                          const std::string& member, std::string_view option) {
  if (move_prior && member_cfg.learner.Frame().frame != world::ObsFrame::kWindow) {
    ThrowInput(
        "{} {} adds the window observation's move scalars to the Q-values: {} has "
        "learner.observation = \"{}\"",
        option, *move_prior, member, member_cfg.learner.observation);
  }
}

std::unique_ptr<fault::FaultTolerantPolicy> MakeEvalPolicy(
    const std::string& run_dir, const std::string& member, const RunConfig& member_cfg,
    const world::ScenarioConfig& scenario, const std::string& base_dir, const world::World& world,
    bool plus, bool loop_guard, std::string name, std::optional<double> move_prior) {
  auto learner = LoadTrainedLearner(member, member_cfg, world);
  if (move_prior) learner->SetMovePrior(*move_prior);
  fault::PolicyBank bank =
      LoadPolicyBank(run_dir, scenario, base_dir, world.num_uavs(), move_prior);
  return std::make_unique<fault::FaultTolerantPolicy>(
      std::move(learner), std::move(bank),
      plus ? fault::ExecutionMode::kPlus : fault::ExecutionMode::kStale, std::move(name),
      loop_guard);
}

}  // namespace sert::train
