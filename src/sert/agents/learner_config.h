// Config of the learners (DESIGN.md §4; paper Table 1, §4.1-4.4). Every number of DESIGN.md
// §4 is a default here and every choice it lists is an option:
//   algo = "sert-dqn"  sert-dqn | madqn | qmix | vdn
//   hidden = [128, 64]        primary MLP in -> 128 -> 64 -> 4, ReLU, linear output
//   lr = 5e-4                 primary Adam learning rate
//   mixer_hidden = 256        SERT hypernetwork S -> 256 -> 256 -> N (ReLU on every layer)
//   mixer_hidden_lr = 3e-4    hypernetwork hidden layers
//   mixer_output_lr = 8e-4    hypernetwork output layer (the paper's "mixture network")
//   qmix_embed = 32           QMIX mixing embed; qmix_lr = 5e-4
//   gamma = 0.99, batch_size = 64, learning_starts = 64, train_every = 1
//   lambda = 0.6 (lambda_schedule = false: constant; true: lambda_start -> lambda_end over
//   lambda_steps training steps); lambda_value = "joint" blends max_A Q_int^t as the paper
//   writes it, "per_uav" blends max_A Q_int^t / N (see README: the joint value is on the
//   scale of N UAVs' returns, which makes the paper's target diverge for N >= 2)
//   target_update_interval = 50 training steps, tau = 0.01 (1 = hard copy)
//   intermediate_trains_primary = false
//   epsilon: linear 1.0 -> 0.01 over 1000 environment steps, or exponential with decay
//   loss = "mse" (or "huber"), grad_clip = 0 (off)
//   observation = "absolute" (DESIGN.md §3), "egocentric" (planes centred on the UAV) or
//   "window" (a fixed-size egocentric window with a coarse map and a frontier-distance plane,
//   world/observation.h; window_radius = 4, coarse_block = 3, coarse_radius = 4)
//   double_q = false (true: bootstrap Q^t(s', argmax_a Q(s', a)), van Hasselt et al. 2016)
// Beyond the paper (README "Learning"; each off by default, so `paper` is unchanged):
//   shared_network = false  one primary Q-network for every UAV, the UAV's index one-hot as
//                           an input, trained on every UAV's transitions (PyMARL's default)
//   n_step = 1              n-step returns in the primary and intermediate targets
//   demonstrations = "none" greedy | boustrophedon | greedy+boustrophedon | optimal (the exact
//                           planner with full map knowledge, small grids only) | optimal-online
//                           (the exact planner on the fleet's map, replanned) | rollout (the
//                           multi-agent rollout over greedy, any grid) | rollout-latency (the
//                           same ranked by the cells' latency, for dense layouts) | lookahead (the
//                           UGV's rollout over the trained network of teacher_run,
//                           fault/learned_lookahead.h: approximate policy iteration): planner
//                           episodes kept in the replay from the start (DQfD, Hester et al. 2018),
//                           with demo_episodes per planner, demo_fraction of each batch, the
//                           large-margin loss (margin 0.8, margin_weight decaying linearly to 0
//                           over margin_decay_steps; 0 = constant) and pretrain_steps updates
//                           on the demonstrations before the first environment step
//   teacher_run = ""        the trained run whose network the lookahead teacher simulates
//                           (demonstrations = "lookahead" only)
//   expert_mix = 0          share of training UAV-steps flown by the (single) demonstrating
//                           planner instead of the learner, each flagged in the replay and
//                           given the large-margin loss like a demonstration: labels on the
//                           states the learner reaches (DAgger, Ross et al. 2011); decays
//                           linearly to 0 over expert_mix_steps env steps (0 = constant)
//   expert_labels = false   the (single) demonstrating planner labels every UAV-step the
//                           learner flies with its own move at that state, kept beside the
//                           learner's move and given the large-margin loss: DAgger's labels
//                           on the learner's own states (Ross et al. 2011), where expert_mix
//                           labels only the states the planner flies from
//   margin_costs = "none"   the large-margin loss's l(a_E, a) from the rollout planner's
//                           lookahead (demonstrations = "rollout", "rollout-latency" or
//                           "lookahead"), which
//                           simulates every move to the episode's end: "none" margin on every other
//                           move (DQfD); "ties" no margin on a move it foresees finishing as soon
//                           as a_E; "steps" margin times the steps more it foresees (AggreVaTe's
//                           cost-sensitive labels, Ross & Bagnell 2014)
//   intermediate_n_step = 0 SERT-DQN: the n of the intermediate (mixing) target's joint return,
//                           where it differs from the primary's (0: n_step)
//   n_step_cut = "none"     "off_label": an n-step return stops before a later step whose
//                           move is off the labelling planner's (expert_labels; a move it
//                           foresaw finishing as soon counts as its own), so that the return
//                           after the first move is the planner's (Watkins' cut with the
//                           planner as the target policy, Watkins 1989, Sutton & Barto §12.10)
//   policy_average = 0      the model saved is an exponential moving average of the online
//                           networks' weights, p <- r·online + (1 − r)·p after every training
//                           step at this rate r (agents/policy_average.h; Polyak averaging);
//                           0: the online networks, as in the paper
//   mixer_state = "grid"    "summary": the mixers read a summary of the UGV's map of a size
//                           that does not depend on the grid (state_blocks² blocks, the UAVs'
//                           positions as fractions of the grid; world/observation.h), so
//                           SERT-DQN+ and a curriculum's mixer fly any grid
//   mixer_per_uav = false   with the summary state, SERT-DQN's hypernetwork gives each UAV's
//                           weight from the blocks, that UAV's slot and the scalars, one
//                           network for every UAV (nn::SertMixer per-agent weights), so the
//                           mixer fits any fleet as well
//   safe_moves = false      actions (and the bootstrap max) only over the moves the UAV does
//                           not know to be blocked (world::SafeMoves): no deadlock of two UAVs
//                           that pick the same cell step after step
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sert/core/config.h"
#include "sert/nn/td_loss.h"
#include "sert/world/observation.h"

namespace sert::agents {

using config::Range;

// ---- the choices of [learner] ----
// Each choice is a string in the schema (config.toml keeps its text, and every config hash
// its value) and an enum in the code: ParseChoices (below) reads the strings once, where a
// part that acts on them is built, and from then on the code compares enums. Each table lists
// the spellings in the order of its enum's values, and the schema accepts exactly those.
enum class Algo { kSert, kMadqn, kQmix, kVdn };
inline constexpr std::array<std::string_view, 4> kAlgoNames = {"sert-dqn", "madqn", "qmix", "vdn"};
enum class LambdaValue { kJoint, kPerUav };
inline constexpr std::array<std::string_view, 2> kLambdaValueNames = {"joint", "per_uav"};
enum class EpsilonSchedule { kLinear, kExponential };
inline constexpr std::array<std::string_view, 2> kEpsilonScheduleNames = {"linear", "exponential"};
// loss: nn::TdLoss.
inline constexpr std::array<std::string_view, 2> kLossNames = {"mse", "huber"};
static_assert(static_cast<int>(nn::TdLoss::kMse) == 0 && static_cast<int>(nn::TdLoss::kHuber) == 1);
// observation: world::ObsFrame.
inline constexpr std::array<std::string_view, 3> kObservationNames = {"absolute", "egocentric",
                                                                      "window"};
static_assert(static_cast<int>(world::ObsFrame::kAbsolute) == 0 &&
              static_cast<int>(world::ObsFrame::kEgocentric) == 1 &&
              static_cast<int>(world::ObsFrame::kWindow) == 2);
// demonstrations: none, or the planner(s) whose episodes are pinned in the replay.
enum class Demonstrations {
  kNone,
  kGreedy,
  kBoustrophedon,
  kGreedyBoustrophedon,
  kOptimal,
  kOptimalOnline,
  kRollout,
  kRolloutLatency,
  kLookahead
};
inline constexpr std::array<std::string_view, 9> kDemonstrationNames = {
    "none",     "greedy",         "boustrophedon", "greedy+boustrophedon",
    "optimal",  "optimal-online", "rollout",       "rollout-latency",
    "lookahead"};
// mixer_state: world::StateKind.
inline constexpr std::array<std::string_view, 2> kMixerStateNames = {"grid", "summary"};
static_assert(static_cast<int>(world::StateKind::kGrid) == 0 &&
              static_cast<int>(world::StateKind::kSummary) == 1);
enum class MarginCosts { kNone, kTies, kSteps };
inline constexpr std::array<std::string_view, 3> kMarginCostNames = {"none", "ties", "steps"};
enum class NStepCut { kNone, kOffLabel };
inline constexpr std::array<std::string_view, 2> kNStepCutNames = {"none", "off_label"};
// The largest move prior β (learner.move_prior, sert eval --move-prior).
inline constexpr double kMaxMovePrior = 100;

struct LearnerConfig {
  std::string algo = "sert-dqn";
  std::vector<int> hidden = {128, 64};
  double lr = 5e-4;
  int mixer_hidden = 256;
  double mixer_hidden_lr = 3e-4;
  double mixer_output_lr = 8e-4;
  int qmix_embed = 32;
  double qmix_lr = 5e-4;
  double gamma = 0.99;
  int batch_size = 64;
  int learning_starts = 64;
  int train_every = 1;
  double lambda = 0.6;
  bool lambda_schedule = false;
  double lambda_start = 0.9;
  double lambda_end = 0.4;
  int lambda_steps = 100000;
  std::string lambda_value = "joint";
  int target_update_interval = 50;
  double tau = 0.01;
  bool intermediate_trains_primary = false;
  std::string epsilon_schedule = "linear";
  double epsilon_start = 1.0;
  double epsilon_end = 0.01;
  int epsilon_steps = 1000;
  double epsilon_decay = 0.995;
  std::string loss = "mse";
  double grad_clip = 0;
  bool double_q = false;
  std::string observation = "absolute";
  int window_radius = 4;
  int coarse_block = 3;
  int coarse_radius = 4;
  bool idle_input = false;
  double move_prior = 0;
  bool shared_network = false;
  bool uav_id_input = true;
  std::string mixer_state = "grid";
  int state_blocks = world::kDefaultStateBlocks;
  bool mixer_per_uav = false;
  int n_step = 1;
  std::string demonstrations = "none";
  std::string teacher_run;
  int demo_episodes = 100;
  double demo_fraction = 0.25;
  double margin = 0.8;
  double margin_weight = 1.0;
  int64_t margin_decay_steps = 0;
  int pretrain_steps = 0;
  double expert_mix = 0;
  int64_t expert_mix_steps = 0;
  bool expert_labels = false;
  std::string margin_costs = "none";
  std::string n_step_cut = "none";
  int intermediate_n_step = 0;
  double policy_average = 0;
  bool safe_moves = false;

  template <class V>
  void Visit(V& v) {
    v.Choice("algo", algo, "learner", kAlgoNames);
    v.Field("hidden", hidden, "primary MLP hidden sizes", Range{1, 65536});
    v.Field("lr", lr, "primary Adam learning rate", Range{0, 1});
    v.Field("mixer_hidden", mixer_hidden, "SERT hypernetwork width", Range{1, 65536});
    v.Field("mixer_hidden_lr", mixer_hidden_lr, "hypernetwork hidden-layer lr", Range{0, 1});
    v.Field("mixer_output_lr", mixer_output_lr, "hypernetwork output-layer lr", Range{0, 1});
    v.Field("qmix_embed", qmix_embed, "QMIX mixing embed size", Range{1, 65536});
    v.Field("qmix_lr", qmix_lr, "QMIX/VDN learning rate (agents and mixer)", Range{0, 1});
    v.Field("gamma", gamma, "discount factor", Range{0, 1});
    v.Field("batch_size", batch_size, "mini-batch size", Range{1, 65536});
    v.Field("learning_starts", learning_starts, "transitions stored before training",
            Range{1, 1e9});
    v.Field("train_every", train_every, "environment steps per training step", Range{1, 1e6});
    v.Field("lambda", lambda, "weight of the intermediate target (constant)", Range{0, 1});
    v.Field("lambda_schedule", lambda_schedule, "schedule lambda linearly instead");
    v.Field("lambda_start", lambda_start, "scheduled lambda at the start", Range{0, 1});
    v.Field("lambda_end", lambda_end, "scheduled lambda at the end", Range{0, 1});
    v.Field("lambda_steps", lambda_steps, "training steps of the lambda schedule", Range{1, 1e12});
    v.Choice("lambda_value", lambda_value,
             "intermediate value in the primary target: joint (paper: max_A Q_int) or per_uav "
             "(max_A Q_int / N, on the scale of one UAV's return)",
             kLambdaValueNames);
    v.Field("target_update_interval", target_update_interval,
            "training steps between target updates", Range{1, 1e9});
    v.Field("tau", tau, "soft target update rate (1 = hard copy)", Range{0, 1});
    v.Field("intermediate_trains_primary", intermediate_trains_primary,
            "back-propagate the intermediate loss into the primary networks");
    v.Choice("epsilon_schedule", epsilon_schedule, "exploration schedule", kEpsilonScheduleNames);
    v.Field("epsilon_start", epsilon_start, "initial epsilon", Range{0, 1});
    v.Field("epsilon_end", epsilon_end, "final epsilon", Range{0, 1});
    v.Field("epsilon_steps", epsilon_steps, "environment steps of the linear decay",
            Range{1, 1e12});
    v.Field("epsilon_decay", epsilon_decay, "per-step factor of the exponential decay",
            Range{0, 1});
    v.Choice("loss", loss, "TD loss", kLossNames);
    v.Field("grad_clip", grad_clip, "global gradient-norm clip (0: off)", Range{0, 1e9});
    v.Choice("observation", observation,
             "frame of the local observation's planes: absolute (DESIGN.md 3), egocentric "
             "(centred on the UAV) or window (fixed size, any grid)",
             kObservationNames);
    v.Field("window_radius", window_radius, "window frame: fine window radius R, (2R+1)^2 cells",
            Range{1, 32});
    v.Field("coarse_block", coarse_block, "window frame: coarse block side in cells", Range{1, 32});
    v.Field("coarse_radius", coarse_radius, "window frame: coarse window radius C, (2C+1)^2 blocks",
            Range{0, 32});
    v.Optional("idle_input", idle_input, false,
               "window frame: one more scalar, the steps since the UAV last entered a cell it "
               "did not know covered, so that retracing covered cells is not the same input");
    v.Optional("move_prior", move_prior, 0.0,
               "window frame: each move's Q-value is the network's plus this times the "
               "observation's scalar for that move toward the nearest cell left (0: none)",
               Range{0, kMaxMovePrior});
    v.Field("shared_network", shared_network,
            "one primary network for every UAV (UAV index one-hot as input)");
    v.Optional("uav_id_input", uav_id_input, true,
               "a shared network takes the UAV index one-hot as input (false: the observation "
               "alone, so it flies any fleet)");
    v.OptionalChoice("mixer_state", mixer_state, "grid",
                     "the mixers' global state: grid (the paper's planes over the whole grid) or "
                     "summary (state_blocks^2 blocks and the UAVs' positions, so the mixer flies "
                     "any grid)",
                     kMixerStateNames);
    v.Optional("state_blocks", state_blocks, world::kDefaultStateBlocks,
               "mixer_state = summary: blocks per side of the state's block planes",
               Range{1, world::kMaxStateBlocks});
    v.Optional("mixer_per_uav", mixer_per_uav, false,
               "mixer_state = summary, sert-dqn: one hypernetwork gives each UAV's weight from the "
               "blocks and that UAV's position, so the mixer flies any fleet");
    v.Field("n_step", n_step, "n-step returns in the primary and intermediate targets",
            Range{1, 64});
    v.Choice("demonstrations", demonstrations, "planner episodes kept in the replay (DQfD)",
             kDemonstrationNames);
    v.Field("demo_episodes", demo_episodes, "demonstration episodes per planner", Range{1, 100000});
    v.Field("demo_fraction", demo_fraction, "share of each primary batch from demonstrations",
            Range{0, 1});
    v.Field("margin", margin, "large-margin loss: l(a_E, a) for a != a_E", Range{0, 100});
    v.Field("margin_weight", margin_weight, "weight of the large-margin loss at the start",
            Range{0, 100});
    v.Field("margin_decay_steps", margin_decay_steps,
            "training steps over which the margin weight decays linearly to 0 (0: constant)",
            Range{0, 1e12});
    v.Field("pretrain_steps", pretrain_steps,
            "updates on the demonstrations before the first environment step", Range{0, 1e7});
    // Optional: listed in a run's config.toml only when set, so that runs published before
    // these keys keep their config hash.
    v.Optional("expert_mix", expert_mix, 0.0,
               "share of the training UAV-steps flown by the demonstrating planner's move, kept "
               "with the large-margin loss (DAgger-style labels on the learner's own states)",
               Range{0, 1});
    v.Optional("expert_mix_steps", expert_mix_steps, int64_t{0},
               "environment steps over which expert_mix decays linearly to 0 (0: constant)",
               Range{0, 1e12});
    v.Optional("expert_labels", expert_labels, false,
               "the demonstrating planner labels every UAV-step the learner flies with its own "
               "move there, given the large-margin loss (DAgger)");
    v.Optional("teacher_run", teacher_run, std::string(),
               "run directory whose trained network the lookahead teacher simulates "
               "(demonstrations = \"lookahead\")");
    v.OptionalChoice("margin_costs", margin_costs, "none",
                     "large-margin l(a_E, a) from the rollout planner's lookahead: none (margin "
                     "on every other move), ties (none on a move foreseen to finish as soon), "
                     "steps (margin times the steps more foreseen)",
                     kMarginCostNames);
    v.Optional("intermediate_n_step", intermediate_n_step, 0,
               "SERT-DQN: n of the intermediate target's joint return (0: n_step)", Range{0, 64});
    v.OptionalChoice("n_step_cut", n_step_cut, "none",
                     "where an n-step return stops early: none, or off_label (before a later "
                     "step whose move is off the labelling planner's)",
                     kNStepCutNames);
    v.Optional("policy_average", policy_average, 0.0,
               "rate r of the moving average of the networks' weights saved as the model, "
               "p <- r*online + (1 - r)*p after every training step (0: the online networks)",
               Range{0, 1});
    v.Field("safe_moves", safe_moves,
            "act and bootstrap only over moves the UAV does not know to be blocked (a known "
            "obstacle, an earlier UAV's target, a swap), as the planners do");
    v.Field("double_q", double_q,
            "double-DQN bootstrap: the online network picks a', the target network values it");
  }

  // The frame of the local observations: observation, with the window frame's numbers.
  world::ObsSpec Frame() const;
  // The mixers' global state: mixer_state, with the summary's block count.
  world::StateSpec State() const;
  // The n of the joint batch's returns: the intermediate target's (SERT-DQN), or the joint loss's.
  int JointNStep() const { return intermediate_n_step > 0 ? intermediate_n_step : n_step; }
};

// The choices of a LearnerConfig as enums (see "the choices of [learner]" above).
struct LearnerChoices {
  Algo algo = Algo::kSert;
  LambdaValue lambda_value = LambdaValue::kJoint;
  EpsilonSchedule epsilon_schedule = EpsilonSchedule::kLinear;
  nn::TdLoss loss = nn::TdLoss::kMse;
  world::ObsFrame observation = world::ObsFrame::kAbsolute;
  Demonstrations demonstrations = Demonstrations::kNone;
  MarginCosts margin_costs = MarginCosts::kNone;
  NStepCut n_step_cut = NStepCut::kNone;

  // QMIX and VDN: the joint TD loss on Q_tot.
  bool JointLoss() const { return algo == Algo::kQmix || algo == Algo::kVdn; }
  bool UsesDemonstrations() const { return demonstrations != Demonstrations::kNone; }
  // The replay keeps the rollout planner's foreseen steps per move (margin_costs).
  bool UsesMarginCosts() const { return margin_costs != MarginCosts::kNone; }
  // n-step returns stop before a step off its label (n_step_cut).
  bool CutsOffLabel() const { return n_step_cut == NStepCut::kOffLabel; }
};

// The choices of `cfg`; a string that is not one of its choices (a config built in code, not
// read) is an InputError naming the key and the value.
LearnerChoices ParseChoices(const LearnerConfig& cfg);

// Epsilon after `env_steps` environment steps of `schedule` (cfg.epsilon_schedule's).
double EpsilonAt(const LearnerConfig& cfg, EpsilonSchedule schedule, long long env_steps);
// Lambda after `train_steps` training steps.
double LambdaAt(const LearnerConfig& cfg, long long train_steps);
// Weight of the large-margin loss after `train_steps` training steps.
double MarginWeightAt(const LearnerConfig& cfg, long long train_steps);
// Share of UAV-steps the demonstrating planner flies after `env_steps` environment steps.
double ExpertMixAt(const LearnerConfig& cfg, long long env_steps);
// The planners whose episodes are the demonstrations (greedy+boustrophedon: both), by their
// names of planners/planner.h; none for kNone.
std::vector<std::string> DemonstrationPlanners(Demonstrations demonstrations);

}  // namespace sert::agents
