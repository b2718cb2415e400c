// Planner demonstrations in the replay (train/demonstrations.h): the episodes of
// learner.demonstrations land pinned in the store, with the planner's own moves, and an exact
// planner that cannot solve the grid is refused by CheckDemonstrations naming the key.
#include "sert/train/demonstrations.h"

#include <gtest/gtest.h>

#include "sert/core/error.h"
#include "sert/planners/planner.h"
#include "sert/planners/rollout.h"
#include "sert/train/run_config.h"
#include "sert/world/env.h"

namespace sert::train {
namespace {

TEST(Demonstrations, OptimalOnlineEpisodesArePinnedWithThePlannersMoves) {
  RunConfig cfg = PresetRunConfig("paper-small", "strong");
  cfg.learner.demonstrations = "optimal-online";
  cfg.learner.demo_episodes = 4;
  auto world = world::World::Make(cfg.scenario);
  CheckDemonstrations(cfg.learner, world, 9);  // 24 free cells: within the exact search
  replay::TransitionStore store(world->rows(), world->cols(), world->num_uavs(), 1000,
                                world::ObsKind::kLocal, cfg.learner.Frame());
  const DemonstrationStats stats = RecordDemonstrations(cfg.learner, world, 9, store);
  EXPECT_EQ(stats.episodes, 4);
  EXPECT_EQ(stats.successes, 4);
  EXPECT_EQ(store.num_demo_groups(), stats.transitions);
  // The first stored step is the planner's first joint move on the same episode.
  world::Env env(world);
  auto planner = planners::MakePlanner("optimal-online", *world);
  const uint64_t episode_seed = planners::EpisodeSeed(DeriveSeed(9, 0xDE30), 0);
  env.Reset(episode_seed);
  planner->BeginEpisode(env, planners::PolicySeed(episode_seed));
  for (int i = 0; i < env.num_uavs(); ++i) {
    const world::Move m = planner->Act(env, i);
    EXPECT_EQ(store.Action(0, i), static_cast<int>(m)) << "UAV " << i;
    env.Choose(i, m);
  }
}

TEST(Demonstrations, AnExactPlannerPastItsLimitsIsRefusedNamingTheKey) {
  RunConfig cfg = PresetRunConfig("paper-large", "strong");
  for (const char* planner : {"optimal", "optimal-online"}) {
    cfg.learner.demonstrations = planner;
    auto world = world::World::Make(cfg.scenario);
    try {
      CheckDemonstrations(cfg.learner, world, 1);
      ADD_FAILURE() << "no InputError for " << planner;
    } catch (const InputError& e) {
      const std::string want = std::string("learner.demonstrations = \"") + planner +
                               "\": the exact search (planner '" + planner + "') handles at most";
      EXPECT_EQ(std::string(e.what()).rfind(want, 0), 0u) << e.what();
    }
  }
  cfg.learner.demonstrations = "greedy";  // no limit to check
  CheckDemonstrations(cfg.learner, world::World::Make(cfg.scenario), 1);
}

TEST(Demonstrations, RolloutDemonstrationsKeepTheStepsItForesawAfterEachMove) {
  // learner.margin_costs: with a store made with move_steps, each demonstrated UAV-step of the
  // rollout planner keeps the steps more than its move's that its lookahead foresaw after each
  // move: 0 for the move flown (the demonstration), -1 (not simulated) for an illegal move,
  // and some step has a move foreseen to be slower. Another planner gives none.
  RunConfig cfg = PresetRunConfig("paper-small", "strong-dagger");
  cfg.learner.demo_episodes = 3;
  cfg.learner.margin_costs = "steps";
  auto world = world::World::Make(cfg.scenario);
  replay::TransitionStore store(world->rows(), world->cols(), world->num_uavs(), 1000,
                                world::ObsKind::kLocal, cfg.learner.Frame(), true);
  const DemonstrationStats stats = RecordDemonstrations(cfg.learner, world, 9, store);
  ASSERT_GT(stats.transitions, 0);
  int known = 0, slower = 0, illegal = 0;
  for (int64_t g = 0; g < store.pinned_groups(); ++g) {
    if (!store.IsTransitionGroup(g)) continue;
    for (int u = 0; u < store.uavs(); ++u) {
      if (!store.Alive(g, u)) continue;
      const int flown = store.Action(g, u);
      const int own = store.ExtraSteps(g, u, flown);
      if (own < 0) continue;  // a back-off or fallback move: a plain demonstration
      ++known;
      EXPECT_EQ(own, 0) << "group " << g << " UAV " << u;
      const uint8_t legal = store.LegalMask(g, u);
      for (int m = 0; m < world::kNumMoves; ++m) {
        // The planner simulates legal moves only: an illegal one has no foreseen steps.
        if ((legal >> m & 1) == 0) {
          EXPECT_EQ(store.ExtraSteps(g, u, m), -1) << "move " << m;
          ++illegal;
        }
        slower += store.ExtraSteps(g, u, m) > 0 ? 1 : 0;
      }
    }
  }
  EXPECT_GT(known, stats.transitions);  // most UAV-steps (2 per step) have them
  EXPECT_GT(slower, 0);
  EXPECT_GT(illegal, 0);  // moves off the 5 x 5 grid were seen
  // The greedy planner has no lookahead.
  world::Env env(world);
  env.Reset(5);
  auto greedy = planners::MakePlanner("greedy", *world);
  greedy->BeginEpisode(env, 5);
  std::array<int, world::kNumMoves> extra{};
  EXPECT_FALSE(TeacherExtraSteps(*greedy, 0, greedy->Act(env, 0), extra));
}

}  // namespace

TEST(Demonstrations, DemonstrationsThatOverflowTheReplayStopNamingTheKeys) {
  RunConfig cfg = PresetRunConfig("paper-small", "strong");
  cfg.learner.demonstrations = "greedy";
  cfg.learner.demo_episodes = 50;
  auto world = world::World::Make(cfg.scenario);
  // About 12 steps an episode: 50 episodes need some 600 groups of 2 UAVs.
  replay::TransitionStore store(world->rows(), world->cols(), world->num_uavs(), 2 * 100,
                                world::ObsKind::kLocal, cfg.learner.Frame());
  try {
    RecordDemonstrations(cfg.learner, world, 9, store);
    FAIL() << "demonstrations past the replay's capacity were pinned";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("of learner.demo_episodes = 50 demonstrations"), std::string::npos) << what;
    EXPECT_NE(what.find("overflow replay.capacity = 200 UAV-transitions"), std::string::npos)
        << what;
  }
  // It stopped after the episode that filled the store, not after all 50.
  EXPECT_LT(store.groups_committed(), 100 + world->max_steps() + 2);
}

}  // namespace sert::train
