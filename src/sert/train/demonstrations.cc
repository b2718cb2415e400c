// Planner demonstrations in the replay store (see demonstrations.h).
#include "sert/train/demonstrations.h"

#include <algorithm>

#include "sert/core/error.h"
#include "sert/fault/learned_lookahead.h"
#include "sert/train/evaluate.h"
#include "sert/train/policy_bank_run.h"
#include "sert/train/trainer.h"
#include "sert/planners/greedy_rollout.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/world/env.h"

namespace sert::train {

namespace {
uint64_t DemoRunSeed(uint64_t seed, size_t planner) {
  return DeriveSeed(seed, 0xDE30 + static_cast<uint64_t>(planner));
}
}  // namespace

std::unique_ptr<world::Policy> MakeTeacher(const std::string& name,
                                           const agents::LearnerConfig& cfg,
                                           const world::World& world) {
  if (name != "lookahead") return planners::MakePlanner(name, world);
  std::shared_ptr<agents::Learner> learner;
  try {
    const std::string run = RunForFleet(cfg.teacher_run, world.num_uavs());
    learner = LoadTrainedLearner(run, ReadRunConfig(run), world);
  } catch (const InputError& e) {
    ThrowInput("learner.teacher_run = \"{}\": {}", cfg.teacher_run, e.what());
  }
  auto inner = std::make_unique<fault::FaultTolerantPolicy>(
      std::move(learner), fault::PolicyBank{}, fault::ExecutionMode::kStale, "teacher");
  try {
    return std::make_unique<fault::LookaheadPolicy>(std::move(inner),
                                                    fault::LookaheadPolicy::kMaxHorizon);
  } catch (const InputError& e) {
    ThrowInput("learner.teacher_run = \"{}\": {}", cfg.teacher_run, e.what());
  }
}

void CheckDemonstrations(const agents::LearnerConfig& cfg,
                         const std::shared_ptr<const world::World>& world, uint64_t seed) {
  const auto planners = agents::DemonstrationPlanners(agents::ParseChoices(cfg).demonstrations);
  for (size_t p = 0; p < planners.size(); ++p) {
    if (planners[p] == "lookahead") (void)MakeTeacher(planners[p], cfg, *world);
    if (!planners::UsesExactSearch(planners[p])) continue;
    world::Env env(world);
    auto policy = planners::MakePlanner(planners[p], *world);
    const uint64_t episode_seed = planners::EpisodeSeed(DemoRunSeed(seed, p), 0);
    env.Reset(episode_seed);
    try {
      policy->BeginEpisode(env, planners::PolicySeed(episode_seed));
    } catch (const InputError& e) {
      ThrowInput("learner.demonstrations = \"{}\": {}", cfg.demonstrations, e.what());
    }
  }
}

int SideIndex(uint64_t episode_seed, int count) {
  if (count <= 1) return 0;
  Rng rng(DeriveSeed(episode_seed, 0x51DE));
  return static_cast<int>(rng.UniformInt(static_cast<uint32_t>(count)));
}

DemonstrationStats RecordDemonstrations(const agents::LearnerConfig& cfg,
                                        const std::shared_ptr<const world::World>& world,
                                        uint64_t seed, replay::TransitionStore& store) {
  return RecordDemonstrations(cfg, std::span(&world, 1), seed, store);
}

DemonstrationStats RecordDemonstrations(const agents::LearnerConfig& cfg,
                                        std::span<const std::shared_ptr<const world::World>> worlds,
                                        uint64_t seed, replay::TransitionStore& store) {
  DemonstrationStats stats;
  const auto planners = agents::DemonstrationPlanners(agents::ParseChoices(cfg).demonstrations);
  if (planners.empty()) return stats;
  const int count = static_cast<int>(worlds.size());
  std::vector<std::unique_ptr<world::Env>> envs;
  for (const auto& w : worlds) envs.push_back(std::make_unique<world::Env>(w));
  for (size_t p = 0; p < planners.size(); ++p) {
    std::vector<std::unique_ptr<world::Policy>> policies;
    for (const auto& w : worlds) policies.push_back(MakeTeacher(planners[p], cfg, *w));
    const uint64_t run_seed = DemoRunSeed(seed, p);
    for (int e = 0; e < cfg.demo_episodes; ++e) {
      const uint64_t episode_seed = planners::EpisodeSeed(run_seed, e);
      const int side = SideIndex(episode_seed, count);
      world::Env& env = *envs[static_cast<size_t>(side)];
      world::Policy* policy = policies[static_cast<size_t>(side)].get();
      env.Reset(episode_seed);
      policy->BeginEpisode(env, planners::PolicySeed(episode_seed));
      while (!env.done()) {
        for (int i = 0; i < env.num_uavs(); ++i) {
          if (!env.alive(i)) continue;
          store.Stage(env, i);
          const world::Move move = policy->Act(env, i);
          KeepTeacherSteps(*policy, i, move, store);
          env.Choose(i, move);
        }
        env.Step();
        policy->EndStep(env);
        store.Commit(env);
        ++stats.transitions;
      }
      ++stats.episodes;
      stats.successes += env.metrics().success ? 1 : 0;
      // Demonstrations that overflow the replay fail now, not after the last episode.
      if (store.groups_committed() + 2 > store.capacity_groups()) {
        ThrowInput(
            "replay: {} of learner.demo_episodes = {} demonstrations ({} steps of {} UAV slots) "
            "overflow replay.capacity = {} UAV-transitions; raise it or lower "
            "learner.demo_episodes",
            stats.episodes, cfg.demo_episodes, store.groups_committed(), store.uavs(),
            store.capacity_groups() * store.uavs());
      }
    }
  }
  store.Pin();
  return stats;
}

bool TeacherMove(world::Policy& teacher, const world::Env& env, int uav, world::Move& move) {
  try {
    move = teacher.Act(env, uav);
  } catch (const InputError&) {
    return false;
  }
  return (env.LegalMask(uav) >> static_cast<int>(move) & 1) != 0;
}

bool TeacherExtraSteps(const world::Policy& teacher, int uav, world::Move label,
                       std::array<int, world::kNumMoves>& extra) {
  const auto* rollout = dynamic_cast<const planners::MoveCosts*>(&teacher);
  if (rollout == nullptr) return false;
  const auto& costs = rollout->costs(uav);
  const int own = costs[static_cast<size_t>(label)].steps;
  if (own < 0) return false;
  for (int m = 0; m < world::kNumMoves; ++m) {
    const int steps = costs[static_cast<size_t>(m)].steps;
    extra[static_cast<size_t>(m)] = steps < 0 ? -1 : std::max(0, steps - own);
  }
  return true;
}

void KeepTeacherSteps(const world::Policy& teacher, int uav, world::Move label,
                      replay::TransitionStore& store) {
  std::array<int, world::kNumMoves> extra{};
  if (store.move_steps() && TeacherExtraSteps(teacher, uav, label, extra)) {
    store.LabelSteps(uav, extra);
  }
}

}  // namespace sert::train
