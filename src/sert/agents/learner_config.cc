// The choices of [learner] parsed, and the exploration, lambda, margin and expert-mix
// schedules (paper Table 1, Algorithm 1, §5.3; see learner_config.h).
#include "sert/agents/learner_config.h"

#include <algorithm>
#include <cmath>

namespace sert::agents {

using config::ParseChoice;

LearnerChoices ParseChoices(const LearnerConfig& cfg) {
  LearnerChoices c;
  c.algo = ParseChoice<Algo>(kAlgoNames, "learner.algo", cfg.algo);
  c.lambda_value =
      ParseChoice<LambdaValue>(kLambdaValueNames, "learner.lambda_value", cfg.lambda_value);
  c.epsilon_schedule = ParseChoice<EpsilonSchedule>(
      kEpsilonScheduleNames, "learner.epsilon_schedule", cfg.epsilon_schedule);
  c.loss = ParseChoice<nn::TdLoss>(kLossNames, "learner.loss", cfg.loss);
  c.observation =
      ParseChoice<world::ObsFrame>(kObservationNames, "learner.observation", cfg.observation);
  c.demonstrations = ParseChoice<Demonstrations>(kDemonstrationNames, "learner.demonstrations",
                                                 cfg.demonstrations);
  c.margin_costs =
      ParseChoice<MarginCosts>(kMarginCostNames, "learner.margin_costs", cfg.margin_costs);
  c.n_step_cut = ParseChoice<NStepCut>(kNStepCutNames, "learner.n_step_cut", cfg.n_step_cut);
  return c;
}

world::ObsSpec LearnerConfig::Frame() const {
  return {ParseChoice<world::ObsFrame>(kObservationNames, "learner.observation", observation),
          window_radius, coarse_block, coarse_radius, idle_input};
}

world::StateSpec LearnerConfig::State() const {
  return {ParseChoice<world::StateKind>(kMixerStateNames, "learner.mixer_state", mixer_state),
          state_blocks};
}

double EpsilonAt(const LearnerConfig& cfg, EpsilonSchedule schedule, long long env_steps) {
  if (schedule == EpsilonSchedule::kExponential) {
    return std::max(cfg.epsilon_end, cfg.epsilon_start * std::pow(cfg.epsilon_decay,
                                                                  static_cast<double>(env_steps)));
  }
  if (env_steps >= cfg.epsilon_steps) return cfg.epsilon_end;  // exactly, not 0.01 + 1e-17
  const double frac = static_cast<double>(env_steps) / cfg.epsilon_steps;
  return cfg.epsilon_start + frac * (cfg.epsilon_end - cfg.epsilon_start);
}

double LambdaAt(const LearnerConfig& cfg, long long train_steps) {
  if (!cfg.lambda_schedule) return cfg.lambda;
  if (train_steps >= cfg.lambda_steps) return cfg.lambda_end;
  const double frac = static_cast<double>(train_steps) / cfg.lambda_steps;
  return cfg.lambda_start + frac * (cfg.lambda_end - cfg.lambda_start);
}

double MarginWeightAt(const LearnerConfig& cfg, long long train_steps) {
  if (cfg.margin_decay_steps <= 0) return cfg.margin_weight;
  if (train_steps >= cfg.margin_decay_steps) return 0.0;
  return cfg.margin_weight *
         (1.0 - static_cast<double>(train_steps) / static_cast<double>(cfg.margin_decay_steps));
}

double ExpertMixAt(const LearnerConfig& cfg, long long env_steps) {
  if (cfg.expert_mix_steps <= 0) return cfg.expert_mix;
  if (env_steps >= cfg.expert_mix_steps) return 0.0;
  return cfg.expert_mix *
         (1.0 - static_cast<double>(env_steps) / static_cast<double>(cfg.expert_mix_steps));
}

std::vector<std::string> DemonstrationPlanners(Demonstrations demonstrations) {
  switch (demonstrations) {
    case Demonstrations::kNone:
      return {};
    case Demonstrations::kGreedyBoustrophedon:
      return {"greedy", "boustrophedon"};
    default:
      return {std::string(kDemonstrationNames[static_cast<size_t>(demonstrations)])};
  }
}

}  // namespace sert::agents
