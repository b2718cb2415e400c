// Demonstrations for DQfD-style learning (Hester et al. 2018, "Deep Q-learning from
// Demonstrations"; README "Learning"): episodes of the non-learning planners of
// learner.demonstrations (greedy, boustrophedon, optimal, optimal-online, rollout, or the
// lookahead over a trained network) played through
// the same environment as the learner and written into the replay store with the learner's own
// snapshots, then pinned there for the whole run (replay/transition_store.h). Episode e of planner
// p (in the order of learner.demonstrations) resets with EpisodeSeed(DeriveSeed(run seed, 0xDE30 +
// p), e), so the demonstrations never repeat a training episode's seed.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "sert/agents/learner_config.h"
#include "sert/replay/transition_store.h"
#include "sert/world/env.h"
#include "sert/world/policy.h"
#include "sert/world/world.h"

namespace sert::train {

struct DemonstrationStats {
  int episodes = 0;
  int64_t transitions = 0;
  int successes = 0;
};

// The teacher `name` of learner.demonstrations (one of DemonstrationPlanners) for `world`: the
// planner of that name (planners::MakePlanner), or for "lookahead" the UGV's rollout over the
// trained network of learner.teacher_run (fault/learned_lookahead.h), simulated to the
// episode's end: approximate policy iteration, the next teacher made from the last network.
// Throws InputError naming learner.teacher_run when it is not a trained run whose network
// flies `world`.
std::unique_ptr<world::Policy> MakeTeacher(const std::string& name,
                                           const agents::LearnerConfig& cfg,
                                           const world::World& world);

// Writes learner.demo_episodes episodes of every demonstrating planner into `store` (which
// must be empty) and pins them. Does nothing when learner.demonstrations is "none". With
// several `worlds` (train.grid_sides) each episode flies the one SideIndex draws for it.
DemonstrationStats RecordDemonstrations(const agents::LearnerConfig& cfg,
                                        std::span<const std::shared_ptr<const world::World>> worlds,
                                        uint64_t seed, replay::TransitionStore& store);
DemonstrationStats RecordDemonstrations(const agents::LearnerConfig& cfg,
                                        const std::shared_ptr<const world::World>& world,
                                        uint64_t seed, replay::TransitionStore& store);

// Which of `count` grids (train.grid_sides) the episode of `episode_seed` flies: uniform, from
// its own stream (0 when there is one).
int SideIndex(uint64_t episode_seed, int count);

// Refuses, before a run writes anything, demonstrations its planners cannot give on `world`:
// the exact planners (optimal, optimal-online) start the first demonstration episode, and an
// instance past the exact search's limits is an InputError naming learner.demonstrations.
void CheckDemonstrations(const agents::LearnerConfig& cfg,
                         const std::shared_ptr<const world::World>& world, uint64_t seed);

// The demonstrating planner's move for UAV `uav` in a live episode (learner.expert_labels and
// expert_mix); false when it has none to give (the exact planners refuse a state with no
// covering plan left within the endurance) or gives one the UAV may not make, and the learner
// flies that step unlabelled.
bool TeacherMove(world::Policy& teacher, const world::Env& env, int uav, world::Move& move);

// learner.margin_costs: after `teacher`'s Act for UAV `uav` returned `label`, the steps more
// than the label's that its lookahead foresaw after each move (-1: a move it did not simulate);
// false when the teacher is not the rollout planner or did not simulate the label (a back-off
// or a fallback move), and the step keeps a plain label.
bool TeacherExtraSteps(const world::Policy& teacher, int uav, world::Move label,
                       std::array<int, world::kNumMoves>& extra);

// Keeps TeacherExtraSteps beside UAV `uav`'s staged transition in `store` (between its Stage
// and Commit) where the store keeps move steps and the teacher has them; otherwise nothing.
void KeepTeacherSteps(const world::Policy& teacher, int uav, world::Move label,
                      replay::TransitionStore& store);

}  // namespace sert::train
