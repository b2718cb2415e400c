// Built-in learner presets (DESIGN.md §4; paper Table 1): named sets of [learner] values that
// `sert train --learner-preset NAME` applies under the run's own config, so a key the config
// file or a --set gives still wins.
//   paper  the numbers of DESIGN.md §4 / paper Table 1 exactly (the defaults)
//   tuned  what learns reliably here (README "Learning"): egocentric observation planes,
//          the λ-blend on the per-UAV scale, ε over 20000 steps, a soft target update
//          (τ = 0.005) every training step and double-DQN targets
//   strong tuned plus the issue-13 learner: a fixed-size window observation, one network
//          shared by the UAVs, 5-step returns and safe moves (README "Learning")
//   strong-demos  strong plus 200 greedy demonstration episodes kept in the replay, a
//          constant large-margin loss on their actions and 2000 pre-training steps (DQfD,
//          docs/results/learning-strong)
//   strong-exact  strong plus 6000 demonstration episodes of the exact planner on the
//          fleet's map (optimal-online), nine tenths of each batch, a constant margin and
//          20000 pre-training steps: the best learner on paper-small (evaluate it with the
//          loop guard), for grids within the exact search's limits (36 free cells; a larger
//          grid is refused before the run starts)
//   strong-rollout  strong plus 1000 demonstration episodes of the rollout planner
//          (planners/greedy_rollout.h; any grid), nine tenths of each batch, a constant
//          margin, 20000 pre-training steps and one training step every 8 environment steps
//   strong-dagger  strong-rollout plus the rollout planner's label on every UAV-step the
//          learner flies (learner.expert_labels, DAgger), given the large-margin loss, with
//          half of each batch from the demonstrations instead of nine tenths
//   strong-ties  strong-dagger with the margin sparing every move the rollout planner's
//          lookahead foresees finishing as soon as its label (learner.margin_costs = "ties"):
//          the label is the set of moves as good as the planner's
//   strong-average  strong-ties with 3000 demonstration episodes instead of 1000, and the
//          saved model the moving average of the networks' weights at the target rate
//          (learner.policy_average = 0.005: Polyak averaging), not the online networks
// `sert train` applies DefaultTrainLearnerPreset (strong-average; strong for qmix and vdn) and
// `sert experiment run` kDefaultLearnerPreset (strong) when none is named;
// `--learner-preset paper` reproduces the paper's algorithm and numbers exactly.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

namespace sert::agents {

struct LearnerPreset {
  std::string_view name;
  std::string_view summary;
  std::string_view toml;  // keys of the [learner] table
};

const std::vector<LearnerPreset>& LearnerPresets();

// "paper, tuned, strong, strong-demos, strong-exact, strong-rollout, strong-dagger,
// strong-ties, strong-average": the names,
// for help texts and messages.
std::string LearnerPresetNames();

// The preset called `name`; InputError listing the known names otherwise.
const LearnerPreset& FindLearnerPreset(std::string_view name);

// The preset of `sert experiment run` when none is named: strong. The experiments compare
// SERT-DQN with QMIX and VDN, whose joint loss has no primary term for demonstrations, so they
// run every algorithm on the same settings, without demonstrations.
inline constexpr std::string_view kDefaultLearnerPreset = "strong";

// The preset of `sert train` when none is named: strong-average for learners with a primary
// loss (sert-dqn, madqn), strong for the joint-loss ones (qmix, vdn), which cannot take
// demonstrations. `sert train` prints the preset it applied.
std::string_view DefaultTrainLearnerPreset(std::string_view algo);

// Inserts the preset's keys into root's [learner] table where the table lacks them (creating
// the table if needed). Throws InputError listing the known names for an unknown preset.
void ApplyLearnerPreset(toml::table& root, std::string_view name);

}  // namespace sert::agents
