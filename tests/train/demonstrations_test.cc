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

}  // namespace
}  // namespace sert::train
