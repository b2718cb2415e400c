// Run configs from presets (see run_config.h).
#include "sert/train/run_config.h"

#include <fmt/format.h>

#include "sert/agents/learner_presets.h"
#include "sert/core/config.h"
#include "sert/core/error.h"
#include "sert/world/presets.h"

namespace sert::train {

void RunConfig::Validate(const std::string& source) const {
  const auto& l = learner;
  const auto& r = replay;
  const agents::LearnerChoices lc = agents::ParseChoices(l);
  const replay::ReplayChoices rc = replay::ParseChoices(r);
  auto fail = [&](const std::string& what) { ThrowInput("{}: {}", source, what); };
  if (l.pretrain_steps > 0 && !lc.UsesDemonstrations()) {
    fail(fmt::format("learner.pretrain_steps = {} needs learner.demonstrations (it is \"none\")",
                     l.pretrain_steps));
  }
  // expert_mix and expert_labels ask one planner, at every step, for its move.
  auto needs_one_planner = [&](const std::string& key, const char* what_for) {
    if (agents::DemonstrationPlanners(lc.demonstrations).size() == 1) return;
    fail(fmt::format(
        "{} needs one demonstrating planner {}: learner.demonstrations must be greedy, "
        "boustrophedon, optimal, optimal-online, rollout or rollout-latency, not \"{}\"",
        key, what_for, l.demonstrations));
  };
  if (l.expert_mix > 0) {
    needs_one_planner(fmt::format("learner.expert_mix = {}", l.expert_mix),
                      "to fly the mixed steps");
  }
  if (l.expert_labels) {
    needs_one_planner("learner.expert_labels = true", "to label the learner's steps");
  }
  if (l.expert_labels && l.margin_weight == 0) {
    fail(
        "learner.expert_labels = true needs the large-margin loss that learns from the labels: "
        "learner.margin_weight must be positive (it is 0)");
  }
  if (lc.UsesMarginCosts() && lc.demonstrations != agents::Demonstrations::kRollout &&
      lc.demonstrations != agents::Demonstrations::kRolloutLatency &&
      lc.demonstrations != agents::Demonstrations::kLookahead) {
    fail(
        fmt::format("learner.margin_costs = \"{}\" needs the rollout planner's lookahead: "
                    "learner.demonstrations must be \"rollout\", \"rollout-latency\" or "
                    "\"lookahead\", not \"{}\"",
                    l.margin_costs, l.demonstrations));
  }
  const bool lookahead = lc.demonstrations == agents::Demonstrations::kLookahead;
  if (lookahead && l.teacher_run.empty()) {
    fail(
        "learner.demonstrations = \"lookahead\" needs learner.teacher_run: the trained run whose "
        "network the teacher simulates");
  }
  if (!lookahead && !l.teacher_run.empty()) {
    fail(fmt::format(
        "learner.teacher_run = \"{}\" is read only by learner.demonstrations = \"lookahead\" "
        "(it is \"{}\")",
        l.teacher_run, l.demonstrations));
  }
  if (!train.grid_sides.empty()) {
    const auto& sc = scenario;
    auto refuse = [&](const std::string& why) {
      fail(fmt::format("train.grid_sides trains on grids of several sizes: {}", why));
    };
    if (l.Frame().frame != world::ObsFrame::kWindow) {
      refuse(
          fmt::format("learner.observation must be \"window\" (it is \"{}\"), whose size "
                      "does not depend on the grid",
                      l.observation));
    }
    if (lc.algo != agents::Algo::kMadqn && lc.algo != agents::Algo::kVdn &&
        l.State().kind != world::StateKind::kSummary) {
      refuse(
          fmt::format("learner.mixer_state must be \"summary\" (it is \"{}\"), a mixer "
                      "input of any grid's size",
                      l.mixer_state));
    }
    if (!sc.map.file.empty()) refuse(fmt::format("map.file = \"{}\" has one size", sc.map.file));
    if (!sc.fleet.starts.empty()) refuse("fleet.starts are cells of one grid (leave it empty)");
    if (!sc.comms.ugv_cell.empty() || !sc.comms.ugv_path.empty()) {
      refuse("comms.ugv_cell and comms.ugv_path are cells of one grid (leave them empty)");
    }
    if (train.midmission_rate > 0) refuse("train.midmission_rate must be 0");
  }
  if (l.idle_input && l.Frame().frame != world::ObsFrame::kWindow) {
    fail(fmt::format(
        "learner.idle_input = true is a scalar of the window observation: learner.observation "
        "must be \"window\" (it is \"{}\")",
        l.observation));
  }
  if (l.move_prior != 0 && l.Frame().frame != world::ObsFrame::kWindow) {
    fail(fmt::format(
        "learner.move_prior = {} adds the window observation's move scalars to the Q-values: "
        "learner.observation must be \"window\" (it is \"{}\")",
        l.move_prior, l.observation));
  }
  if (!l.uav_id_input && !l.shared_network) {
    fail(
        "learner.uav_id_input = false applies to one network shared by the UAVs: "
        "learner.shared_network must be true (per-UAV networks take no index)");
  }
  const world::StateSpec state = l.State();
  if (state.kind != world::StateKind::kGrid &&
      (lc.algo == agents::Algo::kMadqn || lc.algo == agents::Algo::kVdn)) {
    fail(fmt::format(
        "learner.mixer_state = \"{}\" is the input of a mixer network: learner.algo \"{}\" has "
        "none (sert-dqn and qmix read it)",
        l.mixer_state, l.algo));
  }
  if (state.blocks != world::kDefaultStateBlocks && state.kind != world::StateKind::kSummary) {
    fail(fmt::format(
        "learner.state_blocks = {} applies to learner.mixer_state = \"summary\" (it is \"{}\")",
        l.state_blocks, l.mixer_state));
  }
  if (l.mixer_per_uav &&
      (lc.algo != agents::Algo::kSert || state.kind != world::StateKind::kSummary)) {
    fail(fmt::format(
        "learner.mixer_per_uav = true weighs the UAVs of SERT-DQN's mixer over the summary "
        "state: it needs learner.algo = \"sert-dqn\" (it is \"{}\") and learner.mixer_state = "
        "\"summary\" (it is \"{}\")",
        l.algo, l.mixer_state));
  }
  if (l.intermediate_n_step > 0 && lc.algo != agents::Algo::kSert) {
    fail(fmt::format(
        "learner.intermediate_n_step = {} applies to SERT-DQN's intermediate target only: "
        "learner.algo must be \"sert-dqn\", not \"{}\" (use learner.n_step)",
        l.intermediate_n_step, l.algo));
  }
  if (lc.CutsOffLabel() && !l.expert_labels) {
    fail(
        "learner.n_step_cut = \"off_label\" cuts the n-step returns at moves off the planner's "
        "labels: learner.expert_labels must be true (it is false)");
  }
  if (rc.similarity_td == replay::SimilarityTd::kStored &&
      rc.sampler != replay::SamplerKind::kSimilarity) {
    fail(
        fmt::format("replay.similarity_td = \"stored\" needs replay.sampler = \"similarity\" "
                    "(it is \"{}\")",
                    r.sampler));
  }
  if (rc.sampler == replay::SamplerKind::kPrioritized && lc.algo == agents::Algo::kMadqn) {
    fail(
        "replay.sampler = \"prioritized\" does not apply to learner.algo = \"madqn\" (MADQN "
        "learns from each UAV's own uniform replay)");
  }
  if (!(r.similar_fraction > 0 && r.similar_fraction + r.less_similar_fraction <= 1 + 1e-9)) {
    fail(
        fmt::format("replay.similar_fraction = {} and replay.less_similar_fraction = {} must be "
                    "positive and sum to at most 1",
                    r.similar_fraction, r.less_similar_fraction));
  }
  if (r.p_similar + r.p_less_similar > 1 + 1e-9) {
    fail(fmt::format("replay.p_similar = {} and replay.p_less_similar = {} must sum to at most 1",
                     r.p_similar, r.p_less_similar));
  }
}

RunConfig PresetRunConfig(std::string_view scenario_preset, std::string_view learner_preset) {
  const std::string source =
      fmt::format("preset {} + learner preset {}", scenario_preset, learner_preset);
  toml::table t = config::ParseToml(world::FindPreset(scenario_preset), source);
  agents::ApplyLearnerPreset(t, learner_preset);
  return config::Read<RunConfig>(t, source);
}

std::string ConfigHash(const RunConfig& cfg) {
  return fmt::format("{:016x}", config::Fnv1a(config::ToToml(cfg)));
}

}  // namespace sert::train
