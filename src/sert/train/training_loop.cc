// The training loop (see training_loop.h; paper Algorithm 1; DESIGN.md §4): a run's parts built
// from its config, a fresh start (curriculum, demonstrations, pre-training), and the loop over
// episodes that reads top to bottom: reset, act (ε-greedy, UAVs in index order, the teacher's
// labels), step, store, sample, update, sync targets, log.
#include "sert/train/training_loop.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <unistd.h>

#include "sert/core/atomic_file.h"
#include "sert/core/error.h"
#include "sert/core/progress.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/train/demonstrations.h"

namespace sert::train {

namespace fs = std::filesystem;

namespace {

std::string FormatLoss(double v) { return std::isnan(v) ? "" : fmt::format("{:.6g}", v); }

// The grids a run's episodes fly: one per train.grid_sides entry, or the [area]'s alone.
std::vector<std::shared_ptr<const world::World>> FlownWorlds(
    const RunConfig& cfg, const std::shared_ptr<const world::World>& area) {
  auto sides = SideWorlds(cfg, *area);
  if (sides.empty()) sides.push_back(area);
  return sides;
}

// The replay holds the largest grid the run flies: its rows (`rows`) or its cols.
int LargestSide(const std::vector<std::shared_ptr<const world::World>>& worlds, bool rows) {
  int side = 0;
  for (const auto& w : worlds) side = std::max(side, rows ? w->rows() : w->cols());
  return side;
}

}  // namespace

std::vector<std::shared_ptr<const world::World>> SideWorlds(const RunConfig& cfg,
                                                            const world::World& area) {
  std::vector<std::shared_ptr<const world::World>> out;
  for (const int side : cfg.train.grid_sides) {
    world::ScenarioConfig sc = cfg.scenario;
    sc.area.cell_from_camera = false;
    sc.area.cell_m = area.cell_m();
    sc.area.width_m = sc.area.height_m = side * area.cell_m();
    std::shared_ptr<const world::World> w;
    try {
      w = world::World::Make(sc);
    } catch (const InputError& e) {
      ThrowInput("train.grid_sides: a side of {} cells: {}", side, e.what());
    }
    if (w->rows() != side || w->cols() != side) {
      ThrowInput("train.grid_sides: a side of {} cells of {} m makes a {} x {} grid", side,
                 area.cell_m(), w->rows(), w->cols());
    }
    out.push_back(std::move(w));
  }
  return out;
}

TrainingLoop::TrainingLoop(RunConfig cfg, std::string run_dir, TrainOptions options)
    : cfg_(std::move(cfg)),
      choices_(agents::ParseChoices(cfg_.learner)),
      run_dir_(std::move(run_dir)),
      options_(options),
      world_(world::World::Make(cfg_.scenario)),
      worlds_(FlownWorlds(cfg_, world_)),
      learner_(agents::MakeLearner(cfg_.learner, cfg_.replay, *world_,
                                   static_cast<uint64_t>(cfg_.train.seed), cfg_.train.threads)),
      store_(LargestSide(worlds_, true), LargestSide(worlds_, false), world_->num_uavs(),
             cfg_.replay.capacity, learner_->obs_kind(), learner_->obs_frame(),
             choices_.UsesMarginCosts(), !cfg_.train.grid_sides.empty()),
      act_rng_(DeriveSeed(static_cast<uint64_t>(cfg_.train.seed), 0xAC7)) {
  // A per-UAV network of a UAV grounded so far would have no transitions to learn from.
  if (cfg_.scenario.fleet.fly_min > 0 && !cfg_.learner.shared_network) {
    ThrowInput(
        "fleet.fly_min = {} trains on the fleet that flies each episode: learner.shared_network "
        "must be true (a per-UAV network learns from its own UAV's flights alone)",
        cfg_.scenario.fleet.fly_min);
  }
  // learner.expert_mix: the demonstrating planner flies that share of the UAV-steps;
  // learner.expert_labels: it labels every UAV-step with its move there.
  const bool teaches = cfg_.learner.expert_mix > 0 || cfg_.learner.expert_labels;
  for (const auto& w : worlds_) {
    envs_.push_back(std::make_unique<world::Env>(w));
    if (teaches) {
      teachers_.push_back(MakeTeacher(
          agents::DemonstrationPlanners(choices_.demonstrations).front(), cfg_.learner, *w));
    }
  }
}

void TrainingLoop::StartFresh() {
  WriteFileAtomic(fs::path(run_dir_) / "config.toml", config::ToToml(cfg_));
  curve_ = kCurveHeader;
  WriteRunJson(run_dir_, cfg_, *world_, "running", loop_);
  const auto t0 = std::chrono::steady_clock::now();
  // ---- curriculum: start from another run's primary networks ----
  if (!cfg_.train.init_from.empty()) learner_->InitFrom(cfg_.train.init_from);
  // ---- demonstrations (DQfD): planner episodes pinned in the replay, then pre-training ----
  RecordDemonstrations(cfg_.learner, worlds_, static_cast<uint64_t>(cfg_.train.seed), store_);
  for (int k = 0; k < cfg_.learner.pretrain_steps; ++k) learner_->PretrainStep(store_);
  // The run's wall time starts here, so that it counts this setup (many demonstration
  // episodes and their pre-training can take as long as the training itself).
  loop_.setup_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  loop_.wall_s = loop_.setup_wall_s;
}

TrainOutcome TrainingLoop::Run() {
  const auto t0 = std::chrono::steady_clock::now();
  const double wall_before = loop_.wall_s;
  auto wall = [&] {
    return wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const int total = cfg_.train.episodes;
  Progress progress(fmt::format("train {}", cfg_.learner.algo), total,
                    options_.progress && ::isatty(1) != 0);
  const auto& lc = cfg_.learner;
  const uint64_t seed = static_cast<uint64_t>(cfg_.train.seed);
  int this_call = 0;
  try {
    while (loop_.episode < total) {
      // ---- reset ----
      const uint64_t episode_seed = planners::EpisodeSeed(seed, loop_.episode);
      // train.grid_sides: the episode's grid, drawn from its seed.
      const auto side =
          static_cast<size_t>(SideIndex(episode_seed, static_cast<int>(envs_.size())));
      world::Env& env = *envs_[side];
      world::Policy* teacher = teachers_.empty() ? nullptr : teachers_[side].get();
      env.Reset(episode_seed);
      const std::vector<int>& precovered = midmission_.Draw(cfg_.train, env, episode_seed);
      if (!precovered.empty()) env.PreCover(precovered);
      double loss_sum = 0, int_loss_sum = 0;
      int loss_n = 0;
      double epsilon = agents::EpsilonAt(lc, choices_.epsilon_schedule, loop_.env_steps);
      // The planner's share of the moves draws from the episode's own stream (nothing to
      // checkpoint: episodes start at checkpoints).
      Rng mix_rng(DeriveSeed(episode_seed, 0xE7));
      if (teacher) teacher->BeginEpisode(env, planners::PolicySeed(episode_seed));
      while (!env.done()) {
        // ---- act: UAVs decide in index order, seeing earlier targets ----
        epsilon = agents::EpsilonAt(lc, choices_.epsilon_schedule, loop_.env_steps);
        const double mix = teacher ? agents::ExpertMixAt(lc, loop_.env_steps) : 0.0;
        for (int i = 0; i < env.num_uavs(); ++i) {
          if (!env.alive(i)) continue;
          store_.Stage(env, i);
          // The planner is asked at most once per UAV-step (its back-offs draw from its
          // own stream), before the UAV chooses, so that it sees what the UAV sees.
          const bool mixed = mix > 0 && mix_rng.Uniform() < mix;
          world::Move taught{};
          const bool taught_ok =
              (lc.expert_labels || mixed) && TeacherMove(*teacher, env, i, taught);
          if (lc.expert_labels && taught_ok) store_.Label(i, taught);
          if (taught_ok) KeepTeacherSteps(*teacher, i, taught, store_);
          world::Move move{};
          if (mixed && taught_ok) {
            move = taught;
            store_.MarkExpert(i);
          } else {
            move = learner_->Act(env, i, epsilon, act_rng_);
          }
          env.Choose(i, move);
        }
        // ---- step and store ----
        env.Step();
        if (teacher) teacher->EndStep(env);
        store_.Commit(env);
        ++loop_.env_steps;
        // ---- sample, update, sync targets (inside TrainStep) ----
        if (store_.num_transitions() >= lc.learning_starts &&
            loop_.env_steps % lc.train_every == 0) {
          const agents::TrainStats s = learner_->TrainStep(store_, env);
          if (s.trained) {
            loss_sum += s.primary_loss;
            int_loss_sum += s.intermediate_loss;
            ++loss_n;
          }
        }
      }
      // ---- log ----
      world::EpisodeMetrics m = env.metrics();
      planners::AddLowerBound(env, m);
      const double nan = std::numeric_limits<double>::quiet_NaN();
      curve_ += fmt::format(
          "{},{},{:.4f},{},{},{},{:.4f},{:.4f},{:.4f},{},{},{}\n", loop_.episode, m.steps,
          m.joint_return, m.coverage_time_s, m.overlap_cells, m.success ? 1 : 0, m.covered_fraction,
          m.lb_gap, epsilon, FormatLoss(loss_n ? loss_sum / loss_n : nan),
          FormatLoss(loss_n && choices_.algo == agents::Algo::kSert ? int_loss_sum / loss_n : nan),
          learner_->train_steps());
      loop_.recent_success.push_back(m.success ? 1 : 0);
      if (loop_.recent_success.size() > 100) loop_.recent_success.pop_front();
      ++loop_.episode;
      ++this_call;
      progress.Update(loop_.episode, fmt::format("success {:.0f}%", 100 * SuccessRate()));
      loop_.wall_s = wall();
      const bool at_end = loop_.episode == total;
      if (at_end || loop_.episode % cfg_.train.checkpoint_every == 0) Checkpoint();
      if (options_.stop_after > 0 && this_call >= options_.stop_after && !at_end) break;
    }
  } catch (const NumericError& e) {
    // Divergence: the last checkpoint stays as it was; run.json says what happened.
    progress.Finish();
    loop_.wall_s = wall();
    const std::string kept =
        checkpoint_episode_ > 0
            ? fmt::format("the last good checkpoint (episode {}) is kept in {}",
                          checkpoint_episode_, (fs::path(run_dir_) / "checkpoint").string())
            : std::string("no checkpoint was written yet");
    const std::string message =
        fmt::format("{} (during episode {}); {}", e.what(), loop_.episode + 1, kept);
    WriteRunJson(run_dir_, cfg_, *world_, "diverged", loop_, message);
    throw NumericError(message);
  }
  progress.Finish();
  TrainOutcome out;
  out.episodes_done = loop_.episode;
  out.finished = loop_.episode == total;
  out.wall_s = loop_.wall_s;
  out.success_rate_last100 = SuccessRate();
  if (out.finished) {
    std::map<std::string, std::string> meta = {{"algo", cfg_.learner.algo},
                                               {"config_hash", ConfigHash(cfg_)}};
    learner_->SaveModel((fs::path(run_dir_) / "model.safetensors").string(), meta);
    WriteRunJson(run_dir_, cfg_, *world_, "finished", loop_);
  }
  return out;
}

double TrainingLoop::SuccessRate() const {
  if (loop_.recent_success.empty()) return 0;
  int s = 0;
  for (int x : loop_.recent_success) s += x;
  return static_cast<double>(s) / static_cast<double>(loop_.recent_success.size());
}

}  // namespace sert::train
