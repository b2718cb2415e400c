// The exact search against the environment itself: its move resolution is Env's on random
// joint moves, its optimum is that of a plain breadth-first search over Env copies on small
// random instances, its bound is admissible and at least lower_bound.h's, and its limits
// are one-line InputErrors.
#include "sert/planners/exact_search.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <functional>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

#include "sert/core/error.h"
#include "sert/core/rng.h"
#include "sert/planners/lower_bound.h"
#include "sert/world/env.h"
#include "test_util.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using ::testing::HasSubstr;
using world::Env;
using world::Move;
using world::Pos;
using world::World;

using testutil::ErrorOf;

ExactRequest RequestFor(const Env& env) {
  ExactRequest r;
  r.truth = &env.truth();
  r.positions = env.starts();
  r.max_steps = env.world().max_steps();
  return r;
}

// The UAVs' cells and the covered cells of `env`, as a key.
std::string StateKey(const Env& env) {
  std::string key;
  for (int i = 0; i < env.num_uavs(); ++i) {
    key.push_back(static_cast<char>(env.truth().Index(env.pos(i))));
  }
  for (int k = 0; k < env.truth().size(); ++k)
    key.push_back(env.Covered(env.truth().At(k)) ? '1' : '0');
  return key;
}

// The least number of steps to cover `start` by breadth-first search over copies of the
// environment and every legal joint move (-1 when none covers within `max_depth`).
int BfsOptimum(const Env& start, int max_depth) {
  if (start.done()) return 0;
  std::unordered_set<std::string> seen;
  std::vector<Env> layer = {start};
  seen.insert(StateKey(start));
  const int n = start.num_uavs();
  for (int depth = 1; depth <= max_depth && !layer.empty(); ++depth) {
    std::vector<Env> next;
    for (const Env& e : layer) {
      int joints = 1;
      for (int i = 0; i < n; ++i) joints *= world::kNumMoves;
      for (int code = 0; code < joints; ++code) {
        std::vector<Move> joint(static_cast<size_t>(n));
        bool legal = true;
        for (int i = 0, c = code; i < n; ++i, c /= world::kNumMoves) {
          joint[static_cast<size_t>(i)] = static_cast<Move>(c % world::kNumMoves);
          legal = legal && (e.LegalMask(i) & (1u << (c % world::kNumMoves))) != 0;
        }
        if (!legal) continue;
        Env child = e;
        child.Step(joint);
        if (child.success()) return depth;
        if (seen.insert(StateKey(child)).second) next.push_back(std::move(child));
      }
    }
    layer = std::move(next);
  }
  return -1;
}

TEST(ExactModel, ResolveIsTheEnvironmentsRule) {
  // Random legal joint moves of 3 and 4 UAVs on crowded maps: every blocked UAV and every
  // cell after the step as in Env::Step.
  Rng rng(17);
  int blocked_seen = 0;
  for (const auto& [rows, cols, obstacles, uavs] :
       std::vector<std::array<int, 4>>{{3, 3, 1, 3}, {2, 4, 0, 4}, {3, 4, 2, 4}}) {
    Env env(World::Make(test::RandomScenario(rows, cols, obstacles, uavs)));
    for (int episode = 0; episode < 30; ++episode) {
      env.Reset(static_cast<uint64_t>(episode));
      const ExactModel model(env.truth(), env.starts(), false);
      for (int step = 0; step < 20 && !env.done(); ++step) {
        std::vector<uint8_t> pos(static_cast<size_t>(uavs));
        std::vector<int8_t> target(static_cast<size_t>(uavs));
        std::vector<Move> joint(static_cast<size_t>(uavs));
        for (int i = 0; i < uavs; ++i) {
          const int cell = model.CellOf(env.pos(i));
          const uint8_t mask = env.LegalMask(i);
          Move m;
          do {
            m = static_cast<Move>(rng.UniformInt(world::kNumMoves));
          } while ((mask & (1u << static_cast<int>(m))) == 0);
          const Pos q = world::Apply(env.pos(i), m);
          pos[static_cast<size_t>(i)] = static_cast<uint8_t>(cell);
          target[static_cast<size_t>(i)] =
              env.truth().Blocked(q) ? ExactModel::kHover : static_cast<int8_t>(model.CellOf(q));
          joint[static_cast<size_t>(i)] = m;
        }
        std::vector<uint8_t> out(static_cast<size_t>(uavs));
        bool blocked[world::kMaxUavs] = {};
        ExactModel::Resolve(uavs, pos.data(), target.data(), out.data(), blocked);
        env.Step(joint);
        for (int i = 0; i < uavs; ++i) {
          EXPECT_EQ(model.PosOf(out[static_cast<size_t>(i)]), env.pos(i));
          EXPECT_EQ(blocked[i], env.last_step(i).blocked);
          blocked_seen += blocked[i] ? 1 : 0;
        }
      }
    }
  }
  EXPECT_GT(blocked_seen, 100);  // the rules were exercised
}

TEST(ExactSearch, OptimumIsTheBreadthFirstOptimumOverTheEnvironment) {
  struct Case {
    int rows, cols, obstacles, uavs, episodes;
    bool mask_known_obstacles;
  };
  int solved = 0;
  std::map<int, int> slack;  // optimum - lower bound
  for (const Case c :
       {Case{3, 3, 1, 2, 12, false}, Case{3, 3, 2, 2, 12, true}, Case{2, 4, 1, 3, 10, false},
        Case{1, 6, 0, 2, 6, false}, Case{3, 4, 2, 1, 6, false}}) {
    world::ScenarioConfig cfg = test::RandomScenario(c.rows, c.cols, c.obstacles, c.uavs);
    cfg.rules.mask_known_obstacles = c.mask_known_obstacles;
    Env env(World::Make(cfg));
    ExactSearch search;
    for (int episode = 0; episode < c.episodes; ++episode) {
      env.Reset(EpisodeSeed(11, episode));
      SCOPED_TRACE(::testing::Message()
                   << c.rows << "x" << c.cols << " episode " << episode << " on\n"
                   << env.truth().ToAscii());
      const int reference = BfsOptimum(env, 16);
      ExactRequest request = RequestFor(env);
      request.mask_obstacle_moves = c.mask_known_obstacles;
      if (reference < 0) {
        // Trapped (or longer than 16 steps, which none of these maps needs).
        EXPECT_THAT(ErrorOf([&] { search.Solve(request); }), HasSubstr("trap the fleet"));
        continue;
      }
      const ExactPlan plan = search.Solve(request);
      EXPECT_EQ(plan.steps, reference);
      EXPECT_LE(plan.first_bound, plan.steps);
      const CoverageBound lb = CoverageLowerBound(env.truth(), env.starts());
      EXPECT_GE(plan.first_bound, lb.steps);
      ++slack[plan.steps - lb.steps];
      ++solved;
      // The plan played through the environment covers everything in plan.steps steps.
      Env replay = env;
      for (int t = 0; t < plan.steps; ++t) {
        const auto n = static_cast<size_t>(c.uavs);
        replay.Step(std::span<const Move>(&plan.moves[static_cast<size_t>(t) * n], n));
        for (int i = 0; i < c.uavs; ++i) {
          EXPECT_EQ(replay.pos(i),
                    plan.positions[static_cast<size_t>(t) * n + static_cast<size_t>(i)]);
        }
      }
      EXPECT_TRUE(replay.success());
      EXPECT_EQ(replay.step(), plan.steps);
    }
  }
  EXPECT_GE(solved, 35);
  EXPECT_GE(slack.rbegin()->first, 1);  // some optimum lies above the lower bound
}

TEST(ExactSearch, SizeLimitsAreInputErrors) {
  ExactSearch search;
  const std::string limits = fmt::format(
      "handles at most {} free cells, free cells x UAVs <= {} and {} UAVs; this episode has ",
      kMaxExactFreeCells, kMaxExactCellsTimesUavs, kMaxExactUavs);
  // 7 x 6 open, one UAV: 42 free cells.
  static_assert(42 > kMaxExactFreeCells);
  Env one(World::Make(test::RandomScenario(7, 6, 0, 1)));
  one.Reset(1);
  EXPECT_THAT(ErrorOf([&] { search.Solve(RequestFor(one)); }),
              HasSubstr(limits + "42 reachable free cells x 1 UAVs = 42"));
  // 5 x 4 open, four UAVs: 20 x 4 = 80.
  static_assert(20 * 4 > kMaxExactCellsTimesUavs);
  Env four(World::Make(test::RandomScenario(5, 4, 0, 4)));
  four.Reset(1);
  EXPECT_THAT(ErrorOf([&] { search.Solve(RequestFor(four)); }),
              HasSubstr(limits + "20 reachable free cells x 4 UAVs = 80"));
  // 3 x 3 open, five UAVs.
  Env five(World::Make(test::RandomScenario(3, 3, 0, 5)));
  five.Reset(1);
  EXPECT_THAT(ErrorOf([&] { search.Solve(RequestFor(five)); }),
              HasSubstr(limits + "9 reachable free cells x 5 UAVs = 45"));
  // The model itself holds at most 64 cells (one mask).
  const world::GridMap open(8, 9);
  const std::vector<Pos> start = {{0, 0}};
  EXPECT_THAT(ErrorOf([&] { ExactModel(open, start, false); }),
              HasSubstr("at most 64 reachable free cells; this map has 72"));
}

TEST(ExactSearch, UavCellsMustBeFree) {
  const world::GridMap map = world::ParseMap(".#.\n", "row");
  const std::vector<Pos> on_obstacle = {{0, 1}};
  ExactRequest request;
  request.truth = &map;
  request.positions = on_obstacle;
  request.max_steps = 10;
  EXPECT_THAT(ErrorOf([&] { ExactSearch().Solve(request); }),
              HasSubstr("UAV cell [0, 1] is not a free cell of the 1x3 map"));
}

TEST(ExactSearch, WorkLimitIsAnInputError) {
  auto world = World::Make(test::PresetConfig("paper-small"));
  Env env(world);
  env.Reset(EpisodeSeed(1, 0));
  ExactSearch search;
  ExactRequest request = RequestFor(env);
  request.max_joint_moves = 3;
  EXPECT_THAT(ErrorOf([&] { search.Solve(request); }),
              HasSubstr("states (its limit is 3 joint moves); this instance is too hard"));
  // The same search object solves the next request in full.
  request.max_joint_moves = kMaxExactJointMoves;
  const ExactPlan plan = search.Solve(request);
  EXPECT_GE(plan.steps, 11);
  EXPECT_GT(plan.joint_moves, plan.expanded);
}

TEST(ExactSearch, CoveredCellsAreNotVisitedAgain) {
  // U...: with columns 1 and 2 already covered only column 3 is left, 3 steps away.
  const std::string path = test::WriteTempFile("row.txt", "U...\n");
  Env env(World::Make(test::MapScenario(path, 1)));
  env.Reset(1);
  ExactRequest request = RequestFor(env);
  const std::vector<int> covered = {1, 2};
  request.covered = covered;
  const ExactPlan plan = ExactSearch().Solve(request);
  EXPECT_EQ(plan.steps, 3);
  request.covered = {};
  const std::vector<int> far = {3};
  request.covered = far;
  EXPECT_EQ(ExactSearch().Solve(request).steps, 2);  // columns 1 and 2
}

}  // namespace
}  // namespace sert::planners
