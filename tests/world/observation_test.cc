// Observation encoders of DESIGN.md §3: the local layout on hand-built views, the views the
// Env gives (earlier targets, MADQN's local-only variant) and the global state.
#include <gtest/gtest.h>

#include <vector>

#include "sert/world/observation.h"
#include "test_util.h"

namespace sert::world {
namespace {

using namespace test;  // NOLINT

constexpr float kSentinel = -7.0f;

// Encodes into a buffer pre-filled with garbage plus one sentinel past the end.
std::vector<float> Local(const LocalView& v) {
  const int size = LocalObsSize(v.rows, v.cols);
  std::vector<float> out(static_cast<size_t>(size) + 1, kSentinel);
  EncodeLocal(v, out.data());
  EXPECT_EQ(out.back(), kSentinel) << "wrote past the end";
  out.pop_back();
  return out;
}

std::vector<float> Global(const GlobalView& g) {
  const int size = GlobalObsSize(g.rows, g.cols, g.uavs);
  std::vector<float> out(static_cast<size_t>(size) + 1, kSentinel);
  EncodeGlobal(g, out.data());
  EXPECT_EQ(out.back(), kSentinel) << "wrote past the end";
  out.pop_back();
  return out;
}

// Plane `k` of an observation over `cells` cells.
std::vector<float> Plane(const std::vector<float>& obs, int k, int cells) {
  return {obs.begin() + k * cells, obs.begin() + (k + 1) * cells};
}

TEST(Observation, Sizes) {
  EXPECT_EQ(LocalObsSize(5, 5), 127);
  EXPECT_EQ(LocalObsSize(15, 15), 1127);
  EXPECT_EQ(LocalObsSize(2, 3), 32);
  EXPECT_EQ(GlobalObsSize(5, 5, 2), 101);
  EXPECT_EQ(GlobalObsSize(15, 15, 5), 1576);
  EXPECT_EQ(GlobalObsSize(1, 3, 2), 13);
}

TEST(Observation, LocalLayoutOnAHandBuiltView) {
  const uint8_t cdm[6] = {kFree, kCov, kObs, kCov, kFree, kObs};
  const Pos others[3] = {P(1, 2), P(1, 2), P(0, 0)};
  const Pos targets[1] = {P(0, 0)};
  LocalView v;
  v.rows = 2;
  v.cols = 3;
  v.cdm = cdm;
  v.self = P(0, 1);
  v.others = others;
  v.num_others = 3;
  v.targets = targets;
  v.num_targets = 1;
  v.endurance_left = 0.25f;
  v.connected = false;
  const std::vector<float> expected = {
      0,     1, 0, 0, 0, 0,  // own position
      1,     0, 0, 0, 0, 2,  // others, a count per cell
      1,     0, 0, 0, 0, 0,  // earlier targets
      0,     1, 0, 1, 0, 0,  // covered
      0,     0, 1, 0, 0, 1,  // obstacles
      0.25f, 0,              // endurance left, connected
  };
  EXPECT_EQ(Local(v), expected);
  v.connected = true;
  v.num_others = 0;
  v.num_targets = 0;
  const auto obs = Local(v);
  EXPECT_EQ(obs[31], 1.0f);
  EXPECT_EQ(Plane(obs, 1, 6), std::vector<float>(6, 0.0f));
  EXPECT_EQ(Plane(obs, 2, 6), std::vector<float>(6, 0.0f));
}

TEST(Observation, EgocentricSizes) {
  EXPECT_EQ(LocalObsSize(5, 5, ObsFrame::kEgocentric), 5 * 81 + 2);
  EXPECT_EQ(LocalObsSize(15, 15, ObsFrame::kEgocentric), 5 * 29 * 29 + 2);
  EXPECT_EQ(LocalObsSize(2, 3, ObsFrame::kEgocentric), 5 * 15 + 2);
  EXPECT_EQ(LocalObsSize(5, 5, ObsFrame::kAbsolute), LocalObsSize(5, 5));
}

// The view of LocalLayoutOnAHandBuiltView in the egocentric frame: the 2 x 3 grid lands in
// a 3 x 5 window with the UAV's cell (0, 1) at the centre (1, 2), i.e. shifted by (+1, +1).
TEST(Observation, EgocentricLayoutOnAHandBuiltView) {
  const uint8_t cdm[6] = {kFree, kCov, kObs, kCov, kFree, kObs};
  const Pos others[3] = {P(1, 2), P(1, 2), P(0, 0)};
  const Pos targets[1] = {P(0, 0)};
  LocalView v;
  v.rows = 2;
  v.cols = 3;
  v.cdm = cdm;
  v.self = P(0, 1);
  v.others = others;
  v.num_others = 3;
  v.targets = targets;
  v.num_targets = 1;
  v.endurance_left = 0.25f;
  v.connected = false;
  v.frame = ObsFrame::kEgocentric;
  const int size = LocalObsSize(2, 3, ObsFrame::kEgocentric);
  std::vector<float> obs(static_cast<size_t>(size) + 1, kSentinel);
  EncodeLocal(v, obs.data());
  EXPECT_EQ(obs.back(), kSentinel) << "wrote past the end";
  obs.pop_back();
  const std::vector<float> expected = {
      0,     0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 0,  // on the grid
      0,     0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 2, 0,  // others, a count per cell
      0,     0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0,  // earlier targets
      0,     0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0,  // covered
      0,     0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,  // obstacles
      0.25f, 0,                                         // endurance left, connected
  };
  EXPECT_EQ(obs, expected);
}

// Moving the UAV moves the window, not what it shows next to the UAV: a covered cell to the
// UAV's right is the same input wherever the UAV is.
TEST(Observation, EgocentricNeighbourIsOneInputEverywhere) {
  std::vector<uint8_t> cdm(25, kFree);
  const int wc = 9;
  const int centre = 4 * wc + 4;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c + 1 < 5; ++c) {
      std::fill(cdm.begin(), cdm.end(), kFree);
      cdm[static_cast<size_t>(r * 5 + c + 1)] = kCov;
      LocalView v;
      v.rows = 5;
      v.cols = 5;
      v.cdm = cdm.data();
      v.self = P(r, c);
      v.frame = ObsFrame::kEgocentric;
      std::vector<float> obs(static_cast<size_t>(LocalObsSize(5, 5, ObsFrame::kEgocentric)));
      EncodeLocal(v, obs.data());
      const auto covered = Plane(obs, 3, 81);
      std::vector<float> want(81, 0.0f);
      want[static_cast<size_t>(centre + 1)] = 1.0f;
      EXPECT_EQ(covered, want) << "UAV at " << r << "," << c;
      EXPECT_EQ(Plane(obs, 0, 81)[static_cast<size_t>(centre)], 1.0f);
    }
  }
}

TEST(Observation, GlobalLayoutOnAHandBuiltView) {
  const uint8_t cdm[3] = {kCov, kFree, kObs};
  const Pos positions[2] = {P(0, 2), kNoPos};
  GlobalView g;
  g.rows = 1;
  g.cols = 3;
  g.uavs = 2;
  g.cdm = cdm;
  g.positions = positions;
  g.endurance_left = 0.5f;
  EXPECT_EQ(Global(g), std::vector<float>({0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5f}));
}

TEST(Observation, EarlierTargetsOnlyForLowerIndices) {
  // 3 x 3 with an obstacle in the centre, UAVs at [0,0], [0,2], [2,2]; all connected.
  Env env = MakeEnv(AsciiScenario("...\n.#.\n...\n", {{0, 0}, {0, 2}, {2, 2}}));
  const int cells = 9;
  LocalScratch scratch;
  auto view_of = [&](int uav) { return Local(MakeLocalView(env, uav, ObsKind::kLocal, scratch)); };

  const auto v0 = view_of(0);
  EXPECT_EQ(Plane(v0, 0, cells), std::vector<float>({1, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(v0, 1, cells), std::vector<float>({0, 0, 1, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(Plane(v0, 2, cells), std::vector<float>(9, 0.0f));
  EXPECT_EQ(Plane(v0, 3, cells), std::vector<float>({1, 0, 1, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(Plane(v0, 4, cells), std::vector<float>({0, 0, 0, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(v0[45], 1.0f);
  EXPECT_EQ(v0[46], 1.0f);

  env.Choose(0, kR);  // target [0,1]
  EXPECT_EQ(Plane(view_of(0), 2, cells), std::vector<float>(9, 0.0f));
  EXPECT_EQ(Plane(view_of(1), 2, cells), std::vector<float>({0, 1, 0, 0, 0, 0, 0, 0, 0}));
  env.Choose(1, kL);  // target [0,1] too: a count of 2 for UAV 2
  EXPECT_EQ(Plane(view_of(1), 2, cells), std::vector<float>({0, 1, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(view_of(2), 2, cells), std::vector<float>({0, 2, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(view_of(0), 2, cells), std::vector<float>(9, 0.0f));
  env.Choose(2, kU);  // target [1,2]; seen by nobody (no UAV after it)
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Plane(view_of(i), 2, cells)[5], 0.0f) << i;
  env.Step();  // UAVs 0 and 1 collide at [0,1]; UAV 2 moves to [1,2]

  const auto after = view_of(1);
  EXPECT_EQ(Plane(after, 0, cells), std::vector<float>({0, 0, 1, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(after, 1, cells), std::vector<float>({1, 0, 0, 0, 0, 1, 0, 0, 0}));
  EXPECT_EQ(Plane(after, 2, cells), std::vector<float>(9, 0.0f));
  EXPECT_EQ(Plane(after, 3, cells), std::vector<float>({1, 0, 1, 0, 0, 1, 0, 0, 1}));
  EXPECT_FLOAT_EQ(after[45], 1.0f - 1.0f / 180.0f);
}

TEST(Observation, LocalOnlyForMadqn) {
  // 1 x 5: UAVs 0 and 1 are neighbours, UAV 2 is 4 cells away (sense radius 1).
  Env env = MakeEnv(AsciiScenario(".....\n", {{0, 0}, {0, 1}, {0, 4}}));
  const int cells = 5;
  LocalScratch scratch;
  auto view_of = [&](int uav, ObsKind kind) {
    return Local(MakeLocalView(env, uav, kind, scratch));
  };
  const auto only0 = view_of(0, ObsKind::kLocalOnly);
  const auto full0 = view_of(0, ObsKind::kLocal);
  EXPECT_EQ(Plane(only0, 1, cells), std::vector<float>({0, 1, 0, 0, 0}));
  EXPECT_EQ(Plane(full0, 1, cells), std::vector<float>({0, 1, 0, 0, 1}));
  EXPECT_EQ(Plane(only0, 3, cells), std::vector<float>({1, 0, 0, 0, 0}));  // own CDM only
  EXPECT_EQ(Plane(full0, 3, cells), std::vector<float>({1, 1, 0, 0, 1}));

  env.Choose(0, kR);  // target [0,1] (UAV 1's cell)
  EXPECT_EQ(Plane(view_of(1, ObsKind::kLocalOnly), 2, cells), std::vector<float>({0, 1, 0, 0, 0}));
  EXPECT_EQ(Plane(view_of(2, ObsKind::kLocalOnly), 2, cells), std::vector<float>(5, 0.0f));
  EXPECT_EQ(Plane(view_of(2, ObsKind::kLocal), 2, cells), std::vector<float>({0, 1, 0, 0, 0}));
  env.Choose(1, kR);
  env.Choose(2, kL);
  env.Step();  // UAV 0 -> [0,1], UAV 1 -> [0,2], UAV 2 -> [0,3]
  // Now UAV 1 sees both neighbours; UAV 0 sees UAV 1 only; own CDMs stay unmerged.
  EXPECT_EQ(Plane(view_of(1, ObsKind::kLocalOnly), 1, cells), std::vector<float>({0, 1, 0, 1, 0}));
  EXPECT_EQ(Plane(view_of(0, ObsKind::kLocalOnly), 1, cells), std::vector<float>({0, 0, 1, 0, 0}));
  EXPECT_EQ(Plane(view_of(1, ObsKind::kLocalOnly), 3, cells), std::vector<float>({0, 1, 1, 0, 0}));
  EXPECT_EQ(Plane(view_of(1, ObsKind::kLocal), 3, cells), std::vector<float>(5, 1.0f));
}

TEST(Observation, LocalOnlyWithRadiusTwoAndAFailedNeighbour) {
  ScenarioConfig cfg = AsciiScenario(".....\n", {{0, 0}, {0, 2}, {0, 1}});
  cfg.fleet.sense_radius = 2;
  cfg.faults.failure.push_back({.uav = 2, .at_step = 0, .after_cells = -1});
  Env env = MakeEnv(cfg);
  LocalScratch scratch;
  const auto v = Local(MakeLocalView(env, 0, ObsKind::kLocalOnly, scratch));
  EXPECT_EQ(Plane(v, 1, 5), std::vector<float>({0, 0, 1, 0, 0}));  // failed UAV 2 unseen
  const auto full = Local(MakeLocalView(env, 0, ObsKind::kLocal, scratch));
  EXPECT_EQ(Plane(full, 1, 5), std::vector<float>({0, 0, 1, 0, 0}));
}

TEST(Observation, DisconnectedUavSeesNoTargetsAndAZeroFlag) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 0, .end_step = 5});
  Env env = MakeEnv(cfg);
  env.Choose(0, kR);
  LocalScratch scratch;
  const auto v = Local(MakeLocalView(env, 1, ObsKind::kLocal, scratch));
  EXPECT_EQ(Plane(v, 1, 4), std::vector<float>(4, 0.0f));  // never heard of UAV 0
  EXPECT_EQ(Plane(v, 2, 4), std::vector<float>(4, 0.0f));
  EXPECT_EQ(Plane(v, 3, 4), std::vector<float>({0, 0, 0, 1}));
  EXPECT_EQ(v[20], 1.0f);  // endurance left
  EXPECT_EQ(v[21], 0.0f);  // connected
}

TEST(Observation, GlobalStateZeroesAFailedSlot) {
  // 3 x 3, obstacle [2,0]; UAV 1 fails at reset.
  ScenarioConfig cfg = AsciiScenario("...\n...\n#..\n", {{1, 0}, {1, 1}, {2, 2}});
  cfg.faults.failure.push_back({.uav = 1, .at_step = 0, .after_cells = -1});
  Env env = MakeEnv(cfg);
  Pos positions[3];
  const GlobalView g = MakeGlobalView(env, positions);
  EXPECT_EQ(g.uavs, 3);
  const auto obs = Global(g);
  ASSERT_EQ(obs.size(), 46u);
  EXPECT_EQ(Plane(obs, 0, 9), std::vector<float>({0, 0, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(obs, 1, 9), std::vector<float>(9, 0.0f));
  EXPECT_EQ(Plane(obs, 2, 9), std::vector<float>({0, 0, 0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(Plane(obs, 3, 9), std::vector<float>({0, 0, 0, 1, 1, 0, 0, 0, 1}));
  EXPECT_EQ(Plane(obs, 4, 9), std::vector<float>({0, 0, 0, 0, 0, 0, 1, 0, 0}));
  EXPECT_EQ(obs[45], 1.0f);
  env.Choose(0, kU);
  env.Choose(2, kL);
  env.Step();
  const auto next = Global(MakeGlobalView(env, positions));
  EXPECT_EQ(Plane(next, 0, 9), std::vector<float>({1, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(next, 2, 9), std::vector<float>({0, 0, 0, 0, 0, 0, 0, 1, 0}));
  EXPECT_FLOAT_EQ(next[45], 1.0f - 1.0f / 180.0f);
}

TEST(Observation, GlobalStateUsesTheUgvsLastKnownPosition) {
  ScenarioConfig cfg = AsciiScenario("....\n", {{0, 0}, {0, 3}});
  cfg.faults.comm_loss.push_back({.uav = 1, .start_step = 1, .end_step = 9});
  Env env = MakeEnv(cfg);
  StepJoint(env, {kR, kL});
  Pos positions[2];
  const auto obs = Global(MakeGlobalView(env, positions));
  EXPECT_EQ(Plane(obs, 0, 4), std::vector<float>({0, 1, 0, 0}));
  EXPECT_EQ(Plane(obs, 1, 4), std::vector<float>({0, 0, 0, 1}));  // stale: really at [0,2]
  EXPECT_EQ(Plane(obs, 2, 4), std::vector<float>({1, 1, 0, 1}));
}

}  // namespace
}  // namespace sert::world

namespace sert::world {
namespace {

using namespace test;  // NOLINT

// The window frame (observation.h) with R = 1, B = 2, C = 1 on hand-built views.
constexpr ObsSpec kSmallWindow{ObsFrame::kWindow, 1, 2, 1};

std::vector<float> Window(const LocalView& v) {
  const int size = LocalObsSize(v.rows, v.cols, v.frame);
  std::vector<float> out(static_cast<size_t>(size) + 1, kSentinel);
  EncodeLocal(v, out.data());
  EXPECT_EQ(out.back(), kSentinel) << "wrote past the end";
  out.pop_back();
  return out;
}

TEST(WindowFrame, SizeDoesNotDependOnTheGrid) {
  const ObsSpec spec{ObsFrame::kWindow, 4, 3, 4};
  EXPECT_EQ(LocalObsSize(5, 5, spec), 7 * 81 + 3 * 81 + 10);
  EXPECT_EQ(LocalObsSize(15, 15, spec), LocalObsSize(5, 5, spec));
  EXPECT_EQ(LocalObsSize(2, 3, kSmallWindow), 7 * 9 + 3 * 9 + 10);
}

TEST(WindowFrame, FrontierDistancesAreShortestPathsAroundKnownObstacles) {
  // . C #
  // C C .     (C covered, # known obstacle): nearest uncovered by 4-neighbour paths.
  const uint8_t cdm[6] = {kFree, kCov, kObs, kCov, kCov, kFree};
  int dist[6];
  FrontierDistances(2, 3, cdm, dist);
  const int expected[6] = {0, 1, -1, 1, 1, 0};
  for (int c = 0; c < 6; ++c) EXPECT_EQ(dist[c], expected[c]) << c;
  // Walled in: nothing uncovered reachable.
  const uint8_t closed[3] = {kCov, kObs, kFree};
  FrontierDistances(1, 3, closed, dist);
  EXPECT_EQ(dist[0], -1);
  EXPECT_EQ(dist[2], 0);
}

// A plain reference: Bellman-Ford style relaxation until nothing changes (no queue, no bits).
std::vector<int> ObsTestFrontierByRelaxation(int rows, int cols, const std::vector<uint8_t>& cdm) {
  std::vector<int> d(cdm.size(), -1);
  for (size_t c = 0; c < cdm.size(); ++c) {
    if (cdm[c] != kObs && cdm[c] != kCov) d[c] = 0;
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) {
        const int c = r * cols + k;
        if (cdm[static_cast<size_t>(c)] == kObs || d[static_cast<size_t>(c)] == 0) continue;
        int best = -1;
        auto take = [&](int n) {
          const int dn = d[static_cast<size_t>(n)];
          if (dn >= 0 && (best < 0 || dn + 1 < best)) best = dn + 1;
        };
        if (r > 0) take(c - cols);
        if (r + 1 < rows) take(c + cols);
        if (k > 0) take(c - 1);
        if (k + 1 < cols) take(c + 1);
        if (best >= 0 && (d[static_cast<size_t>(c)] < 0 || best < d[static_cast<size_t>(c)])) {
          d[static_cast<size_t>(c)] = best;
          changed = true;
        }
      }
    }
  }
  return d;
}

TEST(WindowFrame, FrontierDistancesEqualAReferenceOnRandomGridsOfEveryWidthClass) {
  // Widths up to 64 take the bit-parallel BFS (BitRowsBfs), wider ones GridBfs; both must give
  // the shortest-path distances. Dense obstacles make walled-in pockets; few uncovered cells
  // make long paths.
  uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<uint32_t>(state >> 33);
  };
  for (const int cols : {1, 2, 5, 15, 31, 63, 64, 65, 70}) {
    for (const int rows : {1, 3, 15, 40}) {
      for (int trial = 0; trial < 6; ++trial) {
        std::vector<uint8_t> cdm(static_cast<size_t>(rows * cols));
        const uint32_t obstacle_pct = 5 + 10 * static_cast<uint32_t>(trial % 3);
        const uint32_t free_pct = trial < 3 ? 2 : 40;
        for (uint8_t& c : cdm) {
          const uint32_t u = next() % 100;
          c = u < obstacle_pct ? kObs : (u < obstacle_pct + free_pct ? kFree : kCov);
        }
        std::vector<int> dist(cdm.size(), 99);
        FrontierDistances(rows, cols, cdm.data(), dist.data());
        EXPECT_EQ(dist, ObsTestFrontierByRelaxation(rows, cols, cdm))
            << rows << " x " << cols << ", trial " << trial;
      }
    }
  }
}

TEST(WindowFrame, FineWindowCoarseBlocksAndMoveScalarsOnAHandBuiltView) {
  // Grid 2 x 3:     row 0: C C #      UAV at (0, 1); another UAV at (1, 2), an earlier
  //                 row 1: . C .      target at (0, 0).
  const uint8_t cdm[6] = {kCov, kCov, kObs, kFree, kCov, kFree};
  const Pos others[1] = {P(1, 2)};
  const Pos targets[1] = {P(0, 0)};
  LocalView v;
  v.rows = 2;
  v.cols = 3;
  v.cdm = cdm;
  v.self = P(0, 1);
  v.others = others;
  v.num_others = 1;
  v.targets = targets;
  v.num_targets = 1;
  v.endurance_left = 0.5f;
  v.connected = true;
  v.frame = kSmallWindow;
  const auto obs = Window(v);
  // The 3 x 3 fine window covers rows -1..1, cols 0..2: its top row is off the grid.
  const std::vector<float> on_grid = {0, 0, 0, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(Plane(obs, 0, 9), on_grid);
  EXPECT_EQ(Plane(obs, 1, 9), (std::vector<float>{0, 0, 0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(Plane(obs, 2, 9), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Plane(obs, 3, 9), (std::vector<float>{0, 0, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_EQ(Plane(obs, 4, 9), (std::vector<float>{0, 0, 0, 0, 0, 1, 0, 0, 0}));
  // Frontier distances: (0,0) 1, (0,1) 2, (1,0) 0, (1,1) 1, (1,2) 0; obstacle 0.
  const float s = kFrontierScale;
  const std::vector<float> frontier = {0, 0, 0, 1 - 1 / s, 1 - 2 / s, 0, 1, 1 - 1 / s, 1};
  const auto got = Plane(obs, 5, 9);
  for (int k = 0; k < 9; ++k)
    EXPECT_FLOAT_EQ(got[static_cast<size_t>(k)], frontier[static_cast<size_t>(k)]) << k;
  // Coarse 3 x 3 window of 2 x 2 blocks; block (1, 1) holds rows -1..0, cols 0..1 (B/2 = 1
  // before the UAV): cells (0,0) C, (0,1) C and two off-grid ones.
  // The work split: (1, 0) is 2 steps from both UAVs (a tie, 0); (1, 2) is the other's (−1).
  EXPECT_EQ(Plane(obs, 6, 9), (std::vector<float>{0, 0, 0, 0, 0, 0, 0, 0, -1}));
  const float* coarse = obs.data() + 7 * 9;
  EXPECT_FLOAT_EQ(coarse[4], 0.0f);      // nothing left to cover
  EXPECT_FLOAT_EQ(coarse[9 + 4], 0.5f);  // half off the grid
  // Block (2, 1): rows 1..2, cols 0..1: (1,0) free, (1,1) covered, two off the grid.
  EXPECT_FLOAT_EQ(coarse[7], 0.25f);
  EXPECT_FLOAT_EQ(coarse[9 + 7], 0.5f);
  // Block (2, 2): rows 1..2, cols 2..3: (1,2) free with the other UAV; three off the grid.
  EXPECT_FLOAT_EQ(coarse[8], 0.25f);
  EXPECT_FLOAT_EQ(coarse[18 + 8], 1.0f);
  const float* scalars = coarse + 27;
  EXPECT_FLOAT_EQ(scalars[0], 0.5f);
  EXPECT_FLOAT_EQ(scalars[1], 1.0f);
  // From distance 2: up is off the grid (−1), down to (1,1) at 1 (+1), left to (0,0) at 1
  // (+1), right into the known obstacle (−1).
  EXPECT_EQ(scalars[2 + static_cast<int>(Move::kUp)], -1.0f);
  EXPECT_EQ(scalars[2 + static_cast<int>(Move::kDown)], 1.0f);
  EXPECT_EQ(scalars[2 + static_cast<int>(Move::kLeft)], 1.0f);
  EXPECT_EQ(scalars[2 + static_cast<int>(Move::kRight)], -1.0f);
  // Toward the UAV's own share ((1, 0), the tie): the same moves lead nearer.
  EXPECT_EQ(scalars[6 + static_cast<int>(Move::kUp)], -1.0f);
  EXPECT_EQ(scalars[6 + static_cast<int>(Move::kDown)], 1.0f);
  EXPECT_EQ(scalars[6 + static_cast<int>(Move::kLeft)], 1.0f);
  EXPECT_EQ(scalars[6 + static_cast<int>(Move::kRight)], -1.0f);
}

// Env::idle_steps counts the steps since the UAV last entered a cell its CDM did not show
// covered (a hover counts); the idle input is one more scalar, min(1, steps / kIdleScale),
// after the window's own, which it leaves as they are.
TEST(WindowFrame, TheIdleInputCountsStepsWithoutANewCell) {
  Env env = MakeEnv(AsciiScenario("....\n....", {{0, 0}}));
  EXPECT_EQ(env.idle_steps(0), 0);
  StepJoint(env, {kR});  // (0, 1) new
  EXPECT_EQ(env.idle_steps(0), 0);
  StepJoint(env, {kL});  // back onto the start: covered
  EXPECT_EQ(env.idle_steps(0), 1);
  StepJoint(env, {kR});
  EXPECT_EQ(env.idle_steps(0), 2);
  env.ChooseUnmasked(0, kU);  // off the grid: it hovers
  env.Step();
  EXPECT_EQ(env.idle_steps(0), 3);
  StepJoint(env, {kD});  // (1, 1) new
  EXPECT_EQ(env.idle_steps(0), 0);
  for (int k = 0; k < 40; ++k) StepJoint(env, {k % 2 == 0 ? kU : kD});
  EXPECT_EQ(env.idle_steps(0), 40);

  const ObsSpec plain{ObsFrame::kWindow, 2, 2, 1};
  const ObsSpec idle{ObsFrame::kWindow, 2, 2, 1, true};
  EXPECT_TRUE(idle.Idle());
  EXPECT_FALSE(ObsSpec(ObsFrame::kAbsolute, 2, 2, 1, true).Idle());
  ASSERT_EQ(LocalObsSize(2, 4, idle), LocalObsSize(2, 4, plain) + 1);
  LocalScratch scratch;
  LocalView v = MakeLocalView(env, 0, ObsKind::kLocal, scratch, idle);
  EXPECT_EQ(v.idle_steps, 40);
  const std::vector<float> with = Window(v);
  v.frame = plain;
  const std::vector<float> without = Window(v);
  EXPECT_EQ(std::vector<float>(with.begin(), with.end() - 1), without);
  EXPECT_EQ(with.back(), 1.0f);  // 40 steps: past the scale
  v.frame = idle;
  v.idle_steps = 8;
  EXPECT_EQ(Window(v).back(), 8.0f / kIdleScale);
  v.idle_steps = 0;
  EXPECT_EQ(Window(v).back(), 0.0f);
  // A new episode starts at zero.
  env.Reset(2);
  EXPECT_EQ(env.idle_steps(0), 0);
}

TEST(WindowFrame, ValuesStayInTheirRangesOnPaperLarge) {
  const ObsSpec spec{ObsFrame::kWindow, 4, 3, 4};
  ScenarioConfig cfg = PresetConfig("paper-large");
  auto world = World::Make(cfg);
  Env env(world);
  env.Reset(5);
  Rng rng(2);
  for (int k = 0; k < 12 && !env.done(); ++k) {
    for (int i = 0; i < env.num_uavs(); ++i) {
      LocalScratch scratch;
      const LocalView v = MakeLocalView(env, i, ObsKind::kLocal, scratch, spec);
      std::vector<float> a(static_cast<size_t>(LocalObsSize(env.rows(), env.cols(), spec)));
      EncodeLocal(v, a.data());
      // Values are shares, counts and the frontier plane: all within [-1, 8].
      for (float x : a) {
        EXPECT_GE(x, -1.0f);
        EXPECT_LE(x, 8.0f);
      }
      env.Choose(i, RandomLegal(env, i, rng));
    }
    env.Step();
  }
}

}  // namespace
}  // namespace sert::world

namespace sert::world {
namespace {

using namespace test;  // NOLINT

// SafeMoves (observation.h): legal moves minus known obstacles, earlier UAVs' targets and swaps.
TEST(SafeMoves, DropsKnownObstaclesEarlierTargetsAndSwaps) {
  // 3 x 3, UAV at the centre (1, 1); (0, 1) a known obstacle; an earlier UAV at (1, 2)
  // moving into (1, 1) (a swap if we move right), another earlier UAV's target (2, 1).
  uint8_t cdm[9] = {kFree, kObs, kFree, kFree, kCov, kFree, kFree, kFree, kFree};
  const Pos targets[2] = {P(1, 1), P(2, 1)};
  const Pos from[2] = {P(1, 2), P(2, 0)};
  const Pos others[2] = {P(1, 2), P(2, 0)};
  LocalView v;
  v.rows = 3;
  v.cols = 3;
  v.cdm = cdm;
  v.self = P(1, 1);
  v.others = others;
  v.num_others = 2;
  v.targets = targets;
  v.num_targets = 2;
  v.target_from = from;
  const uint8_t all = kBitUp | kBitDown | kBitLeft | kBitRight;
  EXPECT_EQ(SafeMoves(v, all), kBitLeft);  // up obstacle, down target, right swap
  // Without the pairing of targets and positions the swap is not known.
  v.target_from = nullptr;
  EXPECT_EQ(SafeMoves(v, all), kBitLeft | kBitRight);
  // Only blocked moves left: the UAV hovers whichever it takes, so the ones that would also
  // block an earlier UAV (onto its target: down) go; the obstacle and the swap stay.
  v.target_from = from;
  EXPECT_EQ(SafeMoves(v, kBitUp | kBitDown), kBitUp);
  EXPECT_EQ(SafeMoves(v, kBitRight | kBitDown), kBitRight);
  // Only moves onto earlier targets: they come back unchanged.
  EXPECT_EQ(SafeMoves(v, kBitDown), kBitDown);
}

TEST(SafeMoves, ACornerUavWithoutASafeMoveDoesNotBlockAnotherUavForEver) {
  // The deadlock a learned fleet of three met on 5 x 5: UAV 2 at the right edge (2, 4) below a
  // known obstacle-free column, (3, 4) a known obstacle, UAV 0 at (2, 3) moving right into UAV
  // 2's cell, UAV 1 moving down into (1, 4). Every move of UAV 2 is blocked; up would block UAV
  // 1 too (the same target) and repeat for ever, so UAV 2 takes the swap or the obstacle.
  ScenarioConfig cfg =
      AsciiScenario(".....\n.....\n.....\n....#\n.....\n", {{2, 3}, {0, 4}, {2, 4}});
  Env env = MakeEnv(cfg);
  env.Choose(0, kR);
  env.Choose(1, kD);
  LocalScratch scratch;
  const LocalView v = MakeLocalView(env, 2, ObsKind::kLocal, scratch);
  ASSERT_EQ(v.cdm[3 * 5 + 4], kObs);  // sensed at the start
  const uint8_t safe = SafeMoves(v, env.LegalMask(2));
  EXPECT_EQ(safe & kBitUp, 0);
  EXPECT_NE(safe, 0);
  // Whichever it takes, UAV 1 reaches (1, 4).
  for (Move m : kAllMoves) {
    if ((safe >> static_cast<int>(m) & 1) == 0) continue;
    Env e = MakeEnv(cfg);
    e.Choose(0, kR);
    e.Choose(1, kD);
    e.Choose(2, m);
    e.Step();
    EXPECT_EQ(e.pos(1), P(1, 4)) << MoveName(m);
  }
}

TEST(SafeMoves, TheLiveViewPairsEarlierTargetsWithTheirUavs) {
  ScenarioConfig cfg = AsciiScenario("...\n...\n", {{0, 0}, {0, 2}});
  Env env = MakeEnv(cfg);
  // UAV 0 at (0, 0) moves right into (0, 1): UAV 1 at (0, 2) must not move left into it.
  env.Choose(0, kR);
  LocalScratch scratch;
  const LocalView v = MakeLocalView(env, 1, ObsKind::kLocal, scratch);
  ASSERT_EQ(v.num_targets, 1);
  EXPECT_EQ(v.target_from[0], P(0, 0));
  EXPECT_EQ(SafeMoves(v, env.LegalMask(1)) & kBitLeft, 0);
  EXPECT_NE(SafeMoves(v, env.LegalMask(1)) & kBitDown, 0);
}

}  // namespace
}  // namespace sert::world
