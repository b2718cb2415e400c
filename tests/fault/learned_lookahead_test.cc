// The UGV's lookahead over a trained policy (fault/learned_lookahead.h): the network in the
// model makes the moves it makes on the environment, the joint move resolves by the
// environment's rules, the move chosen never costs more in the model than the network's own,
// and the lookahead takes nothing from a UAV out of contact, which its model holds where the
// UGV's shadow predicts it.
#include "sert/fault/learned_lookahead.h"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "common/test_helpers.h"
#include "fault_test_util.h"
#include "sert/fault/fault_runner.h"
#include "sert/planners/rollout.h"
#include "sert/train/evaluate.h"
#include "sert/train/run_config.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT
using testutil::ErrorOf;
using world::Move;
using world::Pos;

// A 6 x 6 grid with 2 random obstacles per episode and 3 UAVs.
std::shared_ptr<const world::World> SmallWorld() {
  world::ScenarioConfig cfg = testutil::SquareGrid(6, 3, 3000);
  cfg.map.obstacles = 2;
  return world::World::Make(cfg);
}

// The window observation with safe moves, so that the model's views carry the earlier
// targets and where they come from (world::SafeMoves reads both).
std::shared_ptr<agents::Learner> WindowLearner(const world::World& w, uint64_t seed) {
  agents::LearnerConfig c = SmallLearner();
  c.observation = "window";
  c.safe_moves = true;
  return agents::MakeLearner(c, replay::ReplayConfig{}, w, seed, 1);
}

LookaheadPolicy::State Model(int cells, std::vector<Pos> pos) {
  LookaheadPolicy::State s;
  s.cdm.assign(static_cast<size_t>(cells), 0);
  s.pos = std::move(pos);
  s.idle.assign(s.pos.size(), 0);
  return s;
}

TEST(LearnedLookahead, TheNetworkInTheModelMovesAsOnTheEnvironment) {
  // In contact every UAV's map is the UGV's, so the model's views are the environment's.
  const auto w = SmallWorld();
  world::Env env(w);
  for (uint64_t net = 1; net <= 2; ++net) {
    auto learner = WindowLearner(*w, net);
    FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
    LookaheadPolicy lookahead(inner, 5);
    for (int k = 0; k < 3; ++k) {
      env.Reset(planners::EpisodeSeed(9, k));
      inner.BeginEpisode(env, 0);
      int compared = 0;
      while (!env.done() && env.step() < 40) {
        lookahead.SetModel(env);
        std::vector<Pos> targets;
        const std::vector<Pos> none(3, world::kNoPos);
        lookahead.PolicyStep(lookahead.model(), env.step(), none, targets);
        for (int i = 0; i < 3; ++i) {
          const Move m = inner.Act(env, i);
          ASSERT_EQ(targets[static_cast<size_t>(i)], world::Apply(env.pos(i), m))
              << "net " << net << " episode " << k << " step " << env.step() << " uav " << i;
          env.Choose(i, m);
          ++compared;
        }
        env.Step();
      }
      EXPECT_GT(compared, 30);
    }
  }
}

TEST(LearnedLookahead, JointMovesResolveByTheEnvironmentsRules) {
  const auto w = world::World::Make(testutil::SquareGrid(4, 3, 3000));
  auto learner = FixedLearner(*w, 1);
  FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
  LookaheadPolicy lookahead(inner, 1);
  world::Env env(w);
  env.Reset(1);
  lookahead.BeginEpisode(env, 0);
  lookahead.SetModel(env);  // the grid's size
  using testutil::P;
  auto resolve = [&](LookaheadPolicy::State s, const std::vector<Pos>& targets) {
    LookaheadPolicy::Cost c;
    lookahead.Resolve(s, targets, c);
    EXPECT_EQ(c.steps, 1);
    return s.pos;
  };
  // The same target: both hover; the third UAV, into the cell one of them holds, too.
  EXPECT_EQ(resolve(Model(16, {P(0, 0), P(0, 2), P(1, 0)}), {P(0, 1), P(0, 1), P(0, 0)}),
            (std::vector<Pos>{P(0, 0), P(0, 2), P(1, 0)}));
  // A swap: both hover; a move into a cell being vacated succeeds.
  EXPECT_EQ(resolve(Model(16, {P(0, 0), P(0, 1), P(2, 2)}), {P(0, 1), P(0, 0), P(2, 3)}),
            (std::vector<Pos>{P(0, 0), P(0, 1), P(2, 3)}));
  EXPECT_EQ(resolve(Model(16, {P(0, 0), P(0, 1), P(3, 3)}), {P(0, 1), P(0, 2), P(3, 2)}),
            (std::vector<Pos>{P(0, 1), P(0, 2), P(3, 2)}));
  // A known obstacle blocks, and so does the UAV it blocked for the one behind it.
  LookaheadPolicy::State s = Model(16, {P(0, 0), P(0, 1), world::kNoPos});
  s.cdm[2] = static_cast<uint8_t>(world::Cell::kObstacle);
  EXPECT_EQ(resolve(s, {P(0, 1), P(0, 2), world::kNoPos}),
            (std::vector<Pos>{P(0, 0), P(0, 1), world::kNoPos}));
}

TEST(LearnedLookahead, TheMoveChosenNeverCostsMoreInTheModelThanTheNetworksOwn) {
  const auto w = SmallWorld();
  world::Env env(w);
  int improved = 0;
  for (uint64_t net = 1; net <= 2; ++net) {
    auto learner = WindowLearner(*w, net);
    FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
    for (int horizon : {1, 4, LookaheadPolicy::kMaxHorizon}) {
      LookaheadPolicy lookahead(inner, horizon);
      for (int k = 0; k < 1; ++k) {
        env.Reset(planners::EpisodeSeed(3, k));
        lookahead.BeginEpisode(env, 0);
        while (!env.done()) {
          for (int i = 0; i < 3; ++i) env.Choose(i, lookahead.Act(env, i));
          EXPECT_FALSE(lookahead.base_cost() < lookahead.joint_cost())
              << "horizon " << horizon << " step " << env.step();
          improved += lookahead.joint_cost() < lookahead.base_cost() ? 1 : 0;
          env.Step();
        }
      }
    }
  }
  EXPECT_GT(improved, 0);  // else the test shows nothing
}

TEST(LearnedLookahead, FinishesTheMissionsARandomNetworkLoopsIn) {
  // Random fixed-weight networks loop in every episode of an open 4 x 4 grid (loop_guard_test).
  // Simulated to the end, the network is one base policy from every state and each step's
  // choice shortens the simulated finish (truncated horizons have no such guarantee: with
  // K = 3 two of these networks still loop).
  const auto w = world::World::Make(OpenScenario(4, 4, {{0, 0}, {3, 3}}));
  world::Env env(w);
  int plain_done = 0, lookahead_done = 0;
  const int episodes = 12;
  for (uint64_t net = 1; net <= 3; ++net) {
    auto learner = FixedLearner(*w, net);
    FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
    LookaheadPolicy lookahead(inner, LookaheadPolicy::kMaxHorizon);
    for (int k = 0; k < episodes; ++k) {
      const uint64_t seed = planners::EpisodeSeed(5, k);
      plain_done += RunFaultEpisode(env, inner, nullptr, seed).metrics.success ? 1 : 0;
      lookahead_done += RunFaultEpisode(env, lookahead, nullptr, seed).metrics.success ? 1 : 0;
    }
  }
  EXPECT_LT(plain_done, 3 * episodes);
  EXPECT_EQ(lookahead_done, 3 * episodes);
}

TEST(LearnedLookahead, AUavOutOfContactFliesTheWrappedPolicy) {
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}, {4, 4}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 0, .end_step = 1000});
  const auto w = world::World::Make(cfg);
  world::Env env(w);
  auto learner = FixedLearner(*w, 2);
  FaultTolerantPolicy plain(learner, {}, ExecutionMode::kStale, "sert-dqn");
  FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
  LookaheadPolicy lookahead(inner, 10);
  env.Reset(4);
  plain.BeginEpisode(env, 0);
  lookahead.BeginEpisode(env, 0);
  for (int step = 0; step < 20 && !env.done(); ++step) {
    ASSERT_FALSE(env.UgvHears(1));
    const Move a = lookahead.Act(env, 0);
    (void)plain.Act(env, 0);
    env.Choose(0, a);
    const Move b = lookahead.Act(env, 1);
    EXPECT_EQ(b, plain.Act(env, 1)) << "step " << step;
    env.Choose(1, b);
    env.Step();
  }
}

TEST(LearnedLookahead, ALostUavIsInTheModelWhereTheShadowPredictsIt) {
  // SERT-DQN+ with UAV 1 out of contact from step 2: the UGV's shadow predicts its cell each
  // step, and the model holds it there (and the cells predicted for it as covered), while the
  // UAV flies the wrapped policy.
  world::ScenarioConfig cfg = OpenScenario(6, 6, {{0, 0}, {5, 5}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 2, .end_step = 1000});
  const auto w = world::World::Make(cfg);
  world::Env env(w);
  auto learner = FixedLearner(*w, 2);
  FaultTolerantPolicy inner(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  LookaheadPolicy lookahead(inner, 10);
  env.Reset(4);
  lookahead.BeginEpisode(env, 0);
  int predicted = 0;
  for (int step = 0; step < 12 && !env.done(); ++step) {
    // At the start of the decision phase, where the lookahead sets its model.
    if (!env.UgvHears(1) && env.PredictedPos(1).Valid()) {
      lookahead.SetModel(env);
      EXPECT_EQ(lookahead.model().pos[1], env.PredictedPos(1)) << "step " << step;
      const uint8_t* broadcast = env.ugv_broadcast_cdm();
      for (size_t c = 0; c < lookahead.model().cdm.size(); ++c) {
        if (broadcast[c] == static_cast<uint8_t>(world::Cell::kCovered)) {
          EXPECT_EQ(lookahead.model().cdm[c], broadcast[c]) << c;
        }
      }
      ++predicted;
    }
    for (int i = 0; i < env.num_uavs(); ++i) env.Choose(i, lookahead.Act(env, i));
    const std::array<uint8_t, world::kMaxUavs> returning{};
    inner.BeforeStep(env, returning.data());  // the shadow predicts (fault_runner.h UgvHook)
    env.Step();
    lookahead.EndStep(env);
  }
  EXPECT_GE(predicted, 5);
}

TEST(LearnedLookahead, RefusesAHorizonOutOfRangeAndALearnerOnItsOwnMap) {
  const auto w = SmallWorld();
  auto learner = FixedLearner(*w, 1);
  FaultTolerantPolicy inner(learner, {}, ExecutionMode::kStale, "sert-dqn");
  EXPECT_NE(ErrorOf([&] { LookaheadPolicy(inner, 0); }).find("[1, 100000]"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              LookaheadPolicy(inner, LookaheadPolicy::kMaxHorizon + 1);
            }).find("--lookahead"),
            std::string::npos);
  auto madqn = FixedLearner(*w, 1, "madqn");
  FaultTolerantPolicy own(madqn, {}, ExecutionMode::kStale, "madqn");
  EXPECT_NE(ErrorOf([&] { LookaheadPolicy(own, 5); }).find("merged map"), std::string::npos);
}

}  // namespace
}  // namespace sert::fault
