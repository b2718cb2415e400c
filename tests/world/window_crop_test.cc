// The window observation on grids over kWindowWholeSide a side (world/observation.h,
// window_observation.cc): its searches run on a crop around the UAV, seeded at the crop's
// border from a guide of blocks. Where every cell left, every other UAV and every shortest
// path lies inside the crop, the encoding is the whole-grid search's to the bit; where the
// cells left are far beyond it, the per-move scalars still lead towards them; and a guide
// reused across views of one Env::map_id gives what a fresh one gives. The map ids themselves:
// UAVs sharing one hold equal maps, and no id names two contents.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/presets.h"
#include "sert/world/world.h"

namespace sert::world {
namespace {

constexpr uint8_t kCoveredCell = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacleCell = static_cast<uint8_t>(Cell::kObstacle);
const ObsSpec kWindowSpec = ObsFrame::kWindow;

std::vector<float> Encode(const LocalView& v) {
  std::vector<float> out(static_cast<size_t>(LocalObsSize(v.rows, v.cols, v.frame)));
  EncodeLocal(v, out.data());
  return out;
}
std::vector<float> EncodeWhole(const LocalView& v) {
  std::vector<float> out(static_cast<size_t>(LocalObsSize(v.rows, v.cols, v.frame)));
  EncodeWindowWholeGrid(v, out.data());
  return out;
}

// The per-move scalars: [0, 4) towards the nearest cell left, [4, 8) towards the own share.
std::vector<float> MoveScalars(const std::vector<float>& obs) {
  return {obs.end() - 8, obs.end()};
}

TEST(WindowCrop, ItIsTheWholeGridSearchWhereEverythingIsNear) {
  // Large grids, the UAV in the middle, at an edge and in a corner (the crop moved inside the
  // grid): the cells left are those within 9 cells of the UAV, with obstacles among them, and
  // the other UAVs and targets lie within 8.
  uint64_t state = 99;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<int>(state >> 33);
  };
  for (const auto& [rows, cols] : {std::pair{100, 100}, std::pair{70, 200}, std::pair{65, 65}}) {
    for (const Pos self : {Pos{static_cast<int16_t>(rows / 2), static_cast<int16_t>(cols / 2)},
                           Pos{0, static_cast<int16_t>(cols / 3)},
                           Pos{static_cast<int16_t>(rows - 1), static_cast<int16_t>(cols - 2)}}) {
      for (int trial = 0; trial < 4; ++trial) {
        std::vector<uint8_t> cdm(static_cast<size_t>(rows * cols), kCoveredCell);
        for (int r = 0; r < rows; ++r) {
          for (int c = 0; c < cols; ++c) {
            if (std::abs(r - self.row) > 9 || std::abs(c - self.col) > 9) continue;
            const bool obstacle = next() % 100 < 8 && !(r == self.row && c == self.col);
            const bool covered = next() % 100 < 30;
            cdm[static_cast<size_t>(r * cols + c)] =
                obstacle ? kObstacleCell : covered ? kCoveredCell : uint8_t{0};
          }
        }
        std::vector<Pos> others, targets;
        for (int k = 0; k < 1 + trial; ++k) {
          const Pos p{static_cast<int16_t>(std::clamp(self.row - 8 + next() % 17, 0, rows - 1)),
                      static_cast<int16_t>(std::clamp(self.col - 8 + next() % 17, 0, cols - 1))};
          if (cdm[static_cast<size_t>(p.row * cols + p.col)] == kObstacleCell) continue;
          (k % 2 == 0 ? others : targets).push_back(p);
        }
        LocalView v;
        v.rows = rows;
        v.cols = cols;
        v.cdm = cdm.data();
        v.self = self;
        v.others = others.data();
        v.num_others = static_cast<int>(others.size());
        v.targets = targets.data();
        v.num_targets = static_cast<int>(targets.size());
        v.frame = kWindowSpec;
        EXPECT_EQ(Encode(v), EncodeWhole(v))
            << rows << " x " << cols << ", UAV at " << self.row << "," << self.col << ", trial "
            << trial;
      }
    }
  }
}

TEST(WindowCrop, CellsLeftFarBeyondTheCropAreHeadedFor) {
  // 200 x 200 cells, all covered but a 3 x 3 patch 170 columns to the right of the UAV, and a
  // wall with one gap on the way: moving right leads nearer, left farther, as in the
  // whole-grid search, towards the cells left and towards the UAV's share of them.
  const int rows = 200, cols = 200;
  std::vector<uint8_t> cdm(static_cast<size_t>(rows * cols), kCoveredCell);
  for (int r = 99; r <= 101; ++r) {
    for (int c = 184; c <= 186; ++c) cdm[static_cast<size_t>(r * cols + c)] = 0;
  }
  for (int r = 0; r < rows; ++r) {
    if (r != 30) cdm[static_cast<size_t>(r * cols + 100)] = kObstacleCell;
  }
  for (const Pos self : {Pos{100, 15}, Pos{30, 60}, Pos{150, 40}}) {
    LocalView v;
    v.rows = rows;
    v.cols = cols;
    v.cdm = cdm.data();
    v.self = self;
    v.frame = kWindowSpec;
    const auto crop = MoveScalars(Encode(v));
    const auto whole = MoveScalars(EncodeWhole(v));
    const int right = static_cast<int>(Move::kRight), left = static_cast<int>(Move::kLeft);
    for (const int base : {0, 4}) {
      EXPECT_EQ(crop[static_cast<size_t>(base + right)], 1.0f) << self.row << "," << self.col;
      EXPECT_EQ(crop[static_cast<size_t>(base + left)], -1.0f) << self.row << "," << self.col;
      EXPECT_EQ(whole[static_cast<size_t>(base + right)], 1.0f);
    }
  }
}

// A mission on a large grid with short radio ranges and comm loss, so the fleet splits into
// groups that merge, part and rejoin; `visit(env)` at every decision phase.
template <class Visit>
void FlyALargeMission(Visit&& visit) {
  ScenarioConfig cfg = PresetScenario("paper-large");
  cfg.area.width_m = cfg.area.height_m = 96 * cfg.area.cell_m;
  cfg.map.obstacles = 0;
  cfg.map.generator = "rooms";
  cfg.fleet.uavs = 8;
  cfg.fleet.endurance_s = 1e6;
  cfg.comms.ugv_range_m = 40 * cfg.area.cell_m;
  cfg.comms.peer_range_m = 16 * cfg.area.cell_m;
  cfg.faults.random_comm_loss_rate = 0.05;
  Env env(World::Make(cfg));
  env.Reset(17);
  uint64_t state = 5;
  for (int step = 0; step < 120 && !env.done(); ++step) {
    visit(env);
    for (int i = 0; i < env.num_uavs(); ++i) {
      if (!env.alive(i)) continue;
      const uint8_t legal = env.LegalMask(i);
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      int k = static_cast<int>(state >> 33) % std::popcount(static_cast<unsigned>(legal));
      for (int m = 0; m < kNumMoves; ++m) {
        if ((legal >> m & 1) != 0 && k-- == 0) env.Choose(i, static_cast<Move>(m));
      }
    }
    env.Step();
  }
}

TEST(WindowCrop, AGuideReusedForOneMapIdIsTheGuideOfThatMap) {
  int reused = 0;
  FlyALargeMission([&](const Env& env) {
    LocalScratch scratch;
    std::vector<std::vector<float>> with_ids;
    for (int i = 0; i < env.num_uavs(); ++i) {
      const LocalView v = MakeLocalView(env, i, ObsKind::kLocal, scratch, kWindowSpec);
      reused += i > 0 && v.map_id >= 0 && v.map_id == env.map_id(i - 1) ? 1 : 0;
      with_ids.push_back(Encode(v));
    }
    // Afresh on another thread, so that this thread's guide lives on into the next step, as
    // an Env's encoder's does.
    std::vector<std::vector<float>> fresh;
    std::thread([&] {
      LocalScratch own;
      for (int i = 0; i < env.num_uavs(); ++i) {
        LocalView v = MakeLocalView(env, i, ObsKind::kLocal, own, kWindowSpec);
        v.map_id = -1;
        fresh.push_back(Encode(v));
      }
    }).join();
    for (int i = 0; i < env.num_uavs(); ++i)
      EXPECT_EQ(with_ids[static_cast<size_t>(i)], fresh[static_cast<size_t>(i)]) << "UAV " << i;
  });
  EXPECT_GT(reused, 50);  // the reuse was exercised
}

TEST(WindowCrop, UavsSharingAMapIdHoldEqualMapsAndNoIdNamesTwo) {
  std::map<int64_t, std::string> contents;
  int shared = 0;
  FlyALargeMission([&](const Env& env) {
    const size_t cells = static_cast<size_t>(env.rows() * env.cols());
    for (int i = 0; i < env.num_uavs(); ++i) {
      const int64_t id = env.map_id(i);
      if (id < 0) continue;
      const std::string map(reinterpret_cast<const char*>(env.cdm(i)), cells);
      const auto [it, added] = contents.emplace(id, map);
      shared += added ? 0 : 1;
      EXPECT_TRUE(it->second == map) << "map id " << id << " names two maps (UAV " << i << ")";
    }
  });
  EXPECT_GT(shared, 100) << contents.size();
  EXPECT_GT(contents.size(), 20u);
}

}  // namespace
}  // namespace sert::world
