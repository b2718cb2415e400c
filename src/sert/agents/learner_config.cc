// Exploration and lambda schedules (paper Table 1, Algorithm 1, §5.3).
#include "sert/agents/learner_config.h"

#include <algorithm>
#include <cmath>

namespace sert::agents {

double EpsilonAt(const LearnerConfig& cfg, long long env_steps) {
  if (cfg.epsilon_schedule == "exponential") {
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

std::vector<std::string> DemonstrationPlanners(const LearnerConfig& cfg) {
  if (cfg.demonstrations == "none") return {};
  if (cfg.demonstrations == "greedy+boustrophedon") return {"greedy", "boustrophedon"};
  return {cfg.demonstrations};
}

}  // namespace sert::agents
