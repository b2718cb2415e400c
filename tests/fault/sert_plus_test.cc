// SERT-DQN+ execution on fixed-weight networks (paper §4.5; DESIGN.md §5): the q_int a
// connected UAV receives, the lost UAV's action, the UGV's shadow prediction with the lost
// UAV's own network on the UGV's replica of its view, the prediction counts, and the stale
// mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fault_test_util.h"
#include "sert/core/error.h"
#include "sert/fault/fault_runner.h"
#include "sert/fault/fault_tolerant_policy.h"
#include "sert/fault/lost_uav_replica.h"
#include "sert/planners/rollout.h"
#include "sert/train/evaluate.h"
#include "sert/world/observation.h"

namespace sert::fault {
namespace {

using namespace testing;  // NOLINT
using world::LocalView;
using world::Pos;

// 5 x 5 open grid, 2 UAVs; UAV 1 is out of contact for steps [1, 5).
std::shared_ptr<const world::World> LossWorld() {
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}, {4, 4}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 1, .end_step = 5});
  return world::World::Make(cfg);
}

QRow QOf(agents::Learner& l, int net, const LocalView& view) {
  QRow q{};
  l.ViewValues(std::span<const int>(&net, 1), std::span<const LocalView>(&view, 1), nullptr,
               std::span<QRow>(&q, 1), {});
  return q;
}

// What the UGV sends each UAV at the start of a step where it hears both.
std::array<QRow, 2> ExpectedQInt(agents::Learner& l, const world::Env& env) {
  world::LocalScratch s0;
  world::LocalScratch s1;
  const std::array<LocalView, 2> views = {world::MakeLocalView(env, 0, world::ObsKind::kLocal, s0),
                                          world::MakeLocalView(env, 1, world::ObsKind::kLocal, s1)};
  const std::array<int, 2> nets = {0, 1};
  std::array<Pos, 2> positions = {env.UgvBelievedPos(0), env.UgvBelievedPos(1)};
  world::GlobalView g;
  g.rows = env.rows();
  g.cols = env.cols();
  g.uavs = 2;
  g.cdm = env.ugv_broadcast_cdm();
  g.positions = positions.data();
  g.endurance_left = env.endurance_left();
  std::array<QRow, 2> q{};
  std::array<float, 2> w{};
  EXPECT_TRUE(l.ViewValues(nets, views, &g, q, w));
  EXPECT_GE(w[0], 0.0f);
  EXPECT_GE(w[1], 0.0f);
  const std::array<uint8_t, 2> legal = {env.LegalMask(0), env.LegalMask(1)};
  const std::array<uint8_t, 2> active = {1, 1};
  return {IntermediateValues(q, w, legal, active, 0), IntermediateValues(q, w, legal, active, 1)};
}

uint8_t InGrid(Pos p, int rows, int cols) {
  uint8_t mask = 0;
  for (world::Move m : world::kAllMoves) {
    const Pos q = world::Apply(p, m);
    if (q.row >= 0 && q.row < rows && q.col >= 0 && q.col < cols) {
      mask |= static_cast<uint8_t>(1u << static_cast<int>(m));
    }
  }
  return mask;
}

TEST(SertPlus, ConnectedUavsReceiveQIntAndTheLostOneKeepsTheLast) {
  auto w = LossWorld();
  auto learner = FixedLearner(*w, 11);
  FaultTolerantPolicy policy(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w);
  env.Reset(3);
  policy.BeginEpisode(env, 0);
  const auto expected = ExpectedQInt(*learner, env);
  const world::Move m0 = policy.Act(env, 0);
  EXPECT_EQ(policy.q_int_last(0), expected[0]);
  EXPECT_EQ(policy.q_int_last(1), expected[1]);
  env.Choose(0, m0);
  env.Choose(1, policy.Act(env, 1));
  const uint8_t returning[2] = {0, 0};
  policy.BeforeStep(env, returning);
  env.Step();
  policy.EndStep(env);
  ASSERT_FALSE(env.UgvHears(1));
  env.Choose(0, policy.Act(env, 0));
  EXPECT_EQ(policy.q_int_last(1), expected[1]);  // the lost UAV heard nothing new
  EXPECT_NE(policy.q_int_last(0), expected[0]);  // UAV 0 got this step's values
}

TEST(SertPlus, LostUavActsOnTheFormulaAndTheUgvShadowsItOnItsOwnView) {
  // The UGV's replica of lost UAV 1 (lost_uav_replica.h), built by hand: the map and UAV 0's
  // position the UGV last broadcast to it, its last heard target as its first cell, each cell
  // it enters covered, no targets heard, connected = 0. On an open grid nothing is hidden from
  // the UGV, so the replica is the UAV's own view and every prediction comes true.
  auto w = LossWorld();
  auto learner = FixedLearner(*w, 12);
  FaultTolerantPolicy policy(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w);
  env.Reset(3);
  policy.BeginEpisode(env, 0);
  const uint8_t returning[2] = {0, 0};
  constexpr auto kCovered = static_cast<uint8_t>(world::Cell::kCovered);
  std::vector<uint8_t> map;
  Pos others[1] = {world::kNoPos};
  Pos target = world::kNoPos, pos = world::kNoPos, next = world::kNoPos;
  std::set<int> predicted, visited;
  int lost_steps = 0;
  for (int t = 0; t < 5; ++t) {
    const bool lost = !env.UgvHears(1);
    if (!lost) {
      map.assign(env.ugv_broadcast_cdm(), env.ugv_broadcast_cdm() + 25);
      others[0] = env.KnownPos(1, 0);
    }
    env.Choose(0, policy.Act(env, 0));
    const QRow q_int_last = policy.q_int_last(1);
    world::LocalScratch own;
    const LocalView own_view = world::MakeLocalView(env, 1, world::ObsKind::kLocal, own);
    const QRow q1 = QOf(*learner, 1, own_view);
    const world::Move m1 = policy.Act(env, 1);
    EXPECT_EQ(m1, lost ? LostUavMove(q1, q_int_last, 2, env.LegalMask(1))
                       : GreedyMove(q1, env.LegalMask(1)))
        << "step " << t;
    env.Choose(1, m1);
    if (!lost) {
      target = world::Apply(env.pos(1), m1);
      policy.BeforeStep(env, returning);
      EXPECT_EQ(env.PredictedPos(1), world::kNoPos);
    } else {
      const bool first = lost_steps++ == 0;
      pos = first ? target : next;
      map[static_cast<size_t>(env.truth().Index(pos))] = kCovered;
      if (first) visited.insert(env.truth().Index(env.pos(1)));
      LocalView v;
      v.rows = 5;
      v.cols = 5;
      v.cdm = map.data();
      v.self = pos;
      v.others = others;
      v.num_others = 1;
      v.endurance_left = env.endurance_left();
      v.connected = false;
      // The replica is the UAV's own view.
      EXPECT_EQ(pos, env.pos(1)) << "step " << t;
      EXPECT_TRUE(std::equal(map.begin(), map.end(), env.cdm(1))) << "step " << t;
      ASSERT_EQ(own_view.num_others, 1);
      EXPECT_EQ(own_view.others[0], others[0]);
      EXPECT_EQ(own_view.num_targets, 0);
      const QRow qs = QOf(*learner, 1, v);
      EXPECT_EQ(qs, q1) << "step " << t;
      next = world::Apply(pos, LostUavMove(qs, q_int_last, 2, InGrid(pos, 5, 5)));
      policy.BeforeStep(env, returning);
      // The exchange broadcasts where the UAV will be when UAV 0 next decides.
      EXPECT_EQ(env.PredictedPos(1), next) << "step " << t;
      EXPECT_TRUE(env.Predicted(1, env.truth().Index(next)));
      EXPECT_TRUE(env.Predicted(1, env.truth().Index(pos)));
      if (first) predicted.insert(env.truth().Index(pos));
      predicted.insert(env.truth().Index(next));
    }
    env.Step();
    policy.EndStep(env);
    if (lost) visited.insert(env.truth().Index(env.pos(1)));
    if (env.done()) break;
  }
  ASSERT_TRUE(env.UgvHears(1));  // the window [1, 5) is over
  EXPECT_EQ(lost_steps, 4);
  int wrong = 0;
  for (int c : predicted) wrong += visited.count(c) == 0 ? 1 : 0;
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(policy.prediction_stats().predicted_cells, static_cast<int>(predicted.size()));
  EXPECT_EQ(policy.prediction_stats().wrong_predictions, 0);
}

// The replica counts the lost UAV's idle steps (Env::idle_steps) as the UAV does: from the
// count it had when last heard, one more per step into a cell the replica's map shows
// covered, zero on a new cell. On an open grid with nothing hidden they agree at every step.
TEST(SertPlus, TheReplicaCountsTheLostUavsIdleStepsAsTheUavDoes) {
  using world::Move;
  world::Env env(world::World::Make(OpenScenario(2, 4, {{0, 0}})));
  env.Reset(1);
  auto step = [&](Move m) {
    const Move joint[1] = {m};
    env.Step(joint);
  };
  step(Move::kRight);
  step(Move::kLeft);
  ASSERT_EQ(env.idle_steps(0), 1);
  LostUavReplica replica;
  replica.Reset(1, 2, 4);
  replica.Heard(env, 0);
  EXPECT_EQ(replica.idle_steps(0), 1);
  replica.HeardTarget(0, world::Apply(env.pos(0), Move::kRight));
  step(Move::kRight);  // onto (0, 1), covered
  const Move lost_moves[] = {Move::kDown, Move::kLeft, Move::kRight, Move::kRight, Move::kUp};
  for (Move m : lost_moves) {
    replica.Advance(env, 0);
    EXPECT_EQ(replica.pos(0), env.pos(0));
    EXPECT_EQ(replica.idle_steps(0), env.idle_steps(0)) << "at " << env.step();
    EXPECT_EQ(replica.View(env, 0).idle_steps, env.idle_steps(0));
    replica.Decide(0, m);
    step(m);
  }
  replica.Advance(env, 0);
  EXPECT_EQ(replica.idle_steps(0), env.idle_steps(0));
  EXPECT_EQ(env.idle_steps(0), 0);  // (0, 2) was new
}

// A SERT-DQN learner with scripted values: Q = `heard` on a connected view, `lost` on a
// disconnected one, every mixing weight 1; the rest is the wrapped learner's.
class ScriptedLearner final : public agents::Learner {
 public:
  ScriptedLearner(std::shared_ptr<agents::Learner> inner, QRow heard, QRow lost)
      : inner_(std::move(inner)), heard_(heard), lost_(lost) {}
  const agents::LearnerConfig& config() const override { return inner_->config(); }
  world::ObsKind obs_kind() const override { return inner_->obs_kind(); }
  int num_uavs() const override { return inner_->num_uavs(); }
  void QValues(const world::Env& env, int uav, std::array<float, 4>& q) override {
    inner_->QValues(env, uav, q);
  }
  world::Move Act(const world::Env& env, int uav, double epsilon, Rng& rng) override {
    return inner_->Act(env, uav, epsilon, rng);
  }
  bool ViewValues(std::span<const int> nets, std::span<const LocalView> views,
                  const world::GlobalView* global, std::span<std::array<float, 4>> q,
                  std::span<float> w) override {
    for (size_t k = 0; k < nets.size(); ++k) q[k] = views[k].connected ? heard_ : lost_;
    if (global == nullptr) return false;
    for (float& x : w) x = 1.0f;
    return true;
  }
  agents::TrainStats TrainStep(const replay::TransitionStore& store,
                               const world::Env& env) override {
    return inner_->TrainStep(store, env);
  }
  agents::TrainStats PretrainStep(const replay::TransitionStore& store) override {
    return inner_->PretrainStep(store);
  }
  long long train_steps() const override { return inner_->train_steps(); }
  agents::PhaseTimes phase_times() const override { return inner_->phase_times(); }
  void InitFrom(const std::string& path) override { inner_->InitFrom(path); }
  void SetMovePrior(double beta) override { inner_->SetMovePrior(beta); }
  void SaveModel(const std::string& path,
                 const std::map<std::string, std::string>& metadata) const override {
    inner_->SaveModel(path, metadata);
  }
  std::map<std::string, std::string> LoadModel(const std::string& path) override {
    return inner_->LoadModel(path);
  }
  void SaveState(const std::string& path) const override { inner_->SaveState(path); }
  void LoadState(const std::string& path) override { inner_->LoadState(path); }

 private:
  std::shared_ptr<agents::Learner> inner_;
  QRow heard_;
  QRow lost_;
};

// A UAV out of contact from the first step has never been heard: the UGV has no position to
// shadow it from, so it makes no prediction and leaves the UAV's slot out of Q_int until the
// first exchange (before the fix: a check failure, and a view centred off the grid).
TEST(SertPlus, AUavLostBeforeTheUgvFirstHearsItIsLeftOutUntilHeard) {
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}, {4, 4}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 0, .end_step = 3});
  auto w = world::World::Make(cfg);
  auto learner = FixedLearner(*w, 13);
  FaultTolerantPolicy policy(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w);
  env.Reset(3);
  policy.BeginEpisode(env, 0);
  const uint8_t returning[2] = {0, 0};
  bool predicted_after_contact = false;
  for (int t = 0; t < 12 && !env.done(); ++t) {
    const bool never_heard = t < 3;
    if (never_heard) {
      ASSERT_FALSE(env.UgvHears(1)) << "step " << t;
      ASSERT_FALSE(env.UgvBelievedPos(1).Valid()) << "step " << t;
    }
    env.Choose(0, policy.Act(env, 0));
    // Q_int as the UGV computes it for UAV 0 with UAV 1's slot left out: w_0 Q_0 alone.
    if (never_heard) {
      world::LocalScratch s0;
      const LocalView v0 = world::MakeLocalView(env, 0, world::ObsKind::kLocal, s0);
      const QRow q0 = QOf(*learner, 0, v0);
      const QRow& got = policy.q_int_last(0);
      // q_int = w_0 * Q_0(a): the same sign pattern and ratios for every a.
      for (int a = 1; a < world::kNumMoves; ++a) {
        EXPECT_NEAR(got[static_cast<size_t>(a)] * q0[0], got[0] * q0[static_cast<size_t>(a)],
                    1e-5f * (1 + std::abs(got[0] * q0[static_cast<size_t>(a)])))
            << "step " << t << " move " << a;
      }
    }
    env.Choose(1, policy.Act(env, 1));
    policy.BeforeStep(env, returning);
    if (never_heard) {
      EXPECT_FALSE(env.PredictedPos(1).Valid()) << "step " << t;
    }
    env.Step();
    policy.EndStep(env);
    predicted_after_contact |= env.PredictedPos(1).Valid();
  }
  EXPECT_TRUE(env.UgvHears(1) || env.done());
  EXPECT_FALSE(predicted_after_contact);  // heard from step 3 on: nothing left to predict
}

TEST(SertPlus, TheLostUavRulesNIsTheNumberOfSurvivors) {
  // Three UAVs, no policy bank: UAV 2 fails after step 1, so the survivors keep the 3-UAV
  // networks, and UAV 1, lost from step 2, weighs its own values by N = 2 UAVs in the
  // mission, not by the 3 its networks were trained for (paper §4.5.1). With Q = (2.5, 0, 0,
  // 0) on a connected view and all weights 1, the q_int UAV 1 last received (step 1, UAVs 0
  // and 1 heard) is (2.5, 0, 0, 0) + 2.5; lost, its Q is (0, 1, 0, 0), so
  //   (N · Q + q_int) / 2 = ((5, 2.5 + N, 2.5, 2.5)) / 2: up for N = 2, down for N = 3.
  world::ScenarioConfig cfg = OpenScenario(5, 5, {{0, 0}, {4, 1}, {4, 0}});
  cfg.faults.failure.push_back({.uav = 2, .at_step = 1, .after_cells = -1});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 2, .end_step = 12});
  auto w = world::World::Make(cfg);
  auto learner =
      std::make_shared<ScriptedLearner>(FixedLearner(*w, 5), QRow{2.5f, 0, 0, 0}, QRow{0, 1, 0, 0});
  FaultTolerantPolicy policy(learner, {}, ExecutionMode::kPlus, "sert-dqn+");
  world::Env env(w);
  env.Reset(1);
  policy.BeginEpisode(env, 0);
  const uint8_t returning[3] = {0, 0, 0};
  for (int t = 0; t < 2; ++t) {
    for (int i = 0; i < 3; ++i) {
      if (env.alive(i)) env.Choose(i, policy.Act(env, i));
    }
    policy.BeforeStep(env, returning);
    env.Step();
    policy.EndStep(env);
  }
  ASSERT_FALSE(env.alive(2));
  ASSERT_FALSE(env.UgvHears(1));
  env.Choose(0, policy.Act(env, 0));
  EXPECT_EQ(policy.survivors(), 2);
  const QRow want_q_int = {5.0f, 2.5f, 2.5f, 2.5f};
  EXPECT_EQ(policy.q_int_last(1), want_q_int);
  ASSERT_EQ(env.pos(1), P(2, 1));  // flew up twice; up and down both legal here
  EXPECT_EQ(policy.Act(env, 1), world::Move::kUp);
  // The UGV's shadow of UAV 1 follows the same rule from the cell UAV 1 last said it would
  // enter, [2, 1] (the UGV last heard it at [3, 1]), and predicts where it will be, [1, 1].
  ASSERT_EQ(env.UgvBelievedPos(1), P(3, 1));
  policy.BeforeStep(env, returning);
  EXPECT_EQ(env.PredictedPos(1), P(1, 1));
}

TEST(SertPlus, NeedsASertDqnLearner) {
  auto w = LossWorld();
  EXPECT_THROW(FaultTolerantPolicy(FixedLearner(*w, 1, "madqn"), {}, ExecutionMode::kPlus, "x"),
               InputError);
}

TEST(StaleMode, MakesNoPredictionAndMatchesTheGreedyLearnedPolicy) {
  // Without +, under the same comm loss, the episode is exactly LearnedPolicy's.
  auto w = LossWorld();
  auto learner = FixedLearner(*w, 13);
  FaultTolerantPolicy stale(learner, {}, ExecutionMode::kStale, "sert-dqn");
  train::LearnedPolicy plain(learner, "sert-dqn");
  world::Env env(w);
  for (int k = 0; k < 5; ++k) {
    const uint64_t seed = planners::EpisodeSeed(9, k);
    const FaultEpisode a = RunFaultEpisode(env, stale, &stale, seed);
    const world::EpisodeMetrics b = planners::RunEpisode(env, plain, seed);
    EXPECT_EQ(a.metrics.steps, b.steps);
    EXPECT_EQ(a.metrics.overlap_cells, b.overlap_cells);
    EXPECT_EQ(a.metrics.coverage_curve, b.coverage_curve);
    EXPECT_EQ(a.faults.predicted_cells, 0);
    EXPECT_EQ(a.faults.first_fault_step, 1);
    EXPECT_GT(a.faults.steps_disconnected, 0);
  }
}

}  // namespace
}  // namespace sert::fault
