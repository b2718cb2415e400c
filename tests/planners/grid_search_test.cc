// BFS distances, multi-source search and deterministic path extraction.
#include "sert/planners/grid_search.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <vector>

#include "sert/world/grid_map.h"
#include "common/test_helpers.h"

namespace sert::planners {
namespace {

using world::ParseMap;

using testutil::P;

TEST(GridSearch, DistancesAroundObstacles) {
  const GridMap map = ParseMap("...\n.#.\n...\n", "ring");
  const std::vector<Pos> src = {P(0, 0)};
  const auto d = BfsDistances(map, src);
  EXPECT_EQ(d[static_cast<size_t>(map.Index(P(2, 2)))], 4);
  EXPECT_EQ(d[static_cast<size_t>(map.Index(P(1, 1)))], kUnreached);
  EXPECT_EQ(d[static_cast<size_t>(map.Index(P(0, 2)))], 2);
}

TEST(GridSearch, SeveralSourcesTakeTheNearest) {
  const GridMap map = ParseMap(".......\n", "row");
  GridBfs bfs(map.rows(), map.cols());
  const std::vector<Pos> src = {P(0, 0), P(0, 6)};
  bfs.Run(src, FreeCells(map));
  EXPECT_EQ(bfs.dist(P(0, 3)), 3);
  EXPECT_EQ(bfs.dist(P(0, 5)), 1);
  EXPECT_EQ(bfs.SourceOf(map.Index(P(0, 5))), P(0, 6));
  // The tie at column 3 goes to the first source.
  EXPECT_EQ(bfs.SourceOf(map.Index(P(0, 3))), P(0, 0));
  EXPECT_EQ(bfs.max_dist(), 3);
  EXPECT_EQ(bfs.num_reached(), 7);
}

TEST(GridSearch, PathsBreakTiesInMoveOrder) {
  // From (0,0) to (1,1): down-then-right and right-then-down are equally short; (1,0) is
  // reached first because `down` precedes `right`.
  const GridMap map = ParseMap("..\n..\n", "square");
  const auto path = ShortestPath(map, P(0, 0), P(1, 1));
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(*path, (std::vector<Move>{Move::kDown, Move::kRight}));
  EXPECT_TRUE(ShortestPath(map, P(1, 1), P(1, 1))->empty());
}

TEST(GridSearch, PathAroundWallAndUnreachable) {
  const GridMap map = ParseMap("...\n##.\n...\n", "detour");
  const auto path = ShortestPath(map, P(2, 0), P(0, 0));
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(*path, (std::vector<Move>{Move::kRight, Move::kRight, Move::kUp, Move::kUp, Move::kLeft,
                                      Move::kLeft}));
  const GridMap split = ParseMap(".#.\n", "split");
  EXPECT_FALSE(ShortestPath(split, P(0, 0), P(0, 2)).has_value());
}

TEST(GridSearch, EdgePredicateRestrictsOnlyTheGivenSteps) {
  // Forbid the first step right from (0,0): (0,1) is then reached through (1,0) and (1,1).
  const GridMap map = ParseMap("..\n..\n", "square");
  GridBfs bfs(2, 2);
  const int start = map.Index(P(0, 0));
  const int right = map.Index(P(0, 1));
  bfs.Run(P(0, 0), [&](int from, int to) { return !(from == start && to == right); });
  EXPECT_EQ(bfs.dist(P(0, 1)), 3);
  EXPECT_EQ(bfs.FirstMove(right), Move::kDown);
  EXPECT_FALSE(bfs.FirstMove(start).has_value());
}

TEST(GridSearch, BitRowsGiveTheDistancesOfTheQueueOnRandomGrids) {
  // The window observation's bit-parallel form (world/grid_search.h BitRowsBfs) against
  // GridBfs, from cell indices and from cells, on grids up to its 64 columns: every distance
  // equal, and with stop_near those at the stop cell and its neighbours.
  uint64_t state = 777;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<uint32_t>(state >> 33);
  };
  world::BitRowsBfs bits;
  for (const int cols : {1, 2, 7, 31, 63, 64}) {
    for (const int rows : {1, 4, 17}) {
      for (int trial = 0; trial < 8; ++trial) {
        const int cells = rows * cols;
        std::vector<uint8_t> blocked(static_cast<size_t>(cells));
        for (uint8_t& b : blocked) b = next() % 100 < 5 + 10 * static_cast<uint32_t>(trial % 3);
        std::vector<int> sources;
        for (int k = 0, n = 1 + trial % 4; k < n; ++k) {
          sources.push_back(static_cast<int>(next() % static_cast<uint32_t>(cells)));
        }
        auto passable = [&](int c) { return blocked[static_cast<size_t>(c)] == 0; };
        GridBfs queue(rows, cols);
        queue.RunFromCells(sources, [&](int, int to) { return passable(to); });
        std::vector<Pos> starts;
        for (const int s : sources) starts.push_back(P(s / cols, s % cols));
        GridBfs from_cells(rows, cols);
        from_cells.Run(starts, [&](int, int to) { return passable(to); });
        EXPECT_EQ(queue.distances(), from_cells.distances());
        bits.SetGrid(rows, cols, passable);
        std::vector<int> dist(static_cast<size_t>(cells), 99);
        bits.Run(sources, dist.data());
        EXPECT_EQ(dist, queue.distances()) << rows << " x " << cols << ", trial " << trial;
        const int stop = static_cast<int>(next() % static_cast<uint32_t>(cells));
        bits.Run(sources, dist.data(), stop);
        const int r = stop / cols, c = stop % cols;
        for (const int q : {stop, r > 0 ? stop - cols : -1, r + 1 < rows ? stop + cols : -1,
                            c > 0 ? stop - 1 : -1, c + 1 < cols ? stop + 1 : -1}) {
          if (q < 0) continue;
          EXPECT_EQ(dist[static_cast<size_t>(q)], queue.dist_at(q)) << q;
        }
      }
    }
  }
}

// Random grids of every width class of BitRowsBfs, with their blocked cells and a few sources.
struct RandomGrid {
  int rows = 0, cols = 0;
  std::vector<uint8_t> blocked;
  std::vector<int> sources;
  bool passable(int c) const { return blocked[static_cast<size_t>(c)] == 0; }
};
template <class Test>
void ForRandomGrids(Test&& test) {
  uint64_t state = 4242;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<uint32_t>(state >> 33);
  };
  for (const int cols : {1, 3, 31, 64}) {
    for (const int rows : {1, 5, 23}) {
      for (int trial = 0; trial < 6; ++trial) {
        RandomGrid g;
        g.rows = rows;
        g.cols = cols;
        g.blocked.resize(static_cast<size_t>(rows * cols));
        for (uint8_t& b : g.blocked) b = next() % 100 < 5 + 10 * static_cast<uint32_t>(trial % 3);
        for (int k = 0, n = 1 + trial % 3; k < n; ++k)
          g.sources.push_back(static_cast<int>(next() % static_cast<uint32_t>(rows * cols)));
        test(g, next);
      }
    }
  }
}

TEST(GridSearch, BitRowsSeedsEnterAtTheirOwnDistance) {
  // A seed (cell, d) acts as a path of d steps into its cell from outside: every distance is
  // the least over the sources (0 + steps) and the passable seeds (d + steps), from one
  // GridBfs per seed.
  world::BitRowsBfs bits;
  ForRandomGrids([&](const RandomGrid& g, auto& next) {
    const int cells = g.rows * g.cols;
    std::vector<world::BitRowsBfs::Seed> seeds;
    for (int k = 0; k < 4; ++k) {
      seeds.push_back({static_cast<int>(next() % static_cast<uint32_t>(cells)),
                       1 + static_cast<int>(next() % 12)});
    }
    std::sort(seeds.begin(), seeds.end(), [](auto a, auto b) { return a.dist < b.dist; });
    auto pass = [&](int, int to) { return g.passable(to); };
    auto reference = [&](std::span<const int> sources) {
      GridBfs from_sources(g.rows, g.cols);
      from_sources.RunFromCells(sources, pass);
      std::vector<int> want = from_sources.distances();
      for (const auto& s : seeds) {
        if (!g.passable(s.cell)) continue;
        GridBfs one(g.rows, g.cols);
        one.RunFromCells(std::span<const int>(&s.cell, 1), pass);
        for (int c = 0; c < cells; ++c) {
          const int d = one.dist_at(c);
          if (d == world::kUnreached) continue;
          int& w = want[static_cast<size_t>(c)];
          if (w == world::kUnreached || s.dist + d < w) w = s.dist + d;
        }
      }
      return want;
    };
    bits.SetGrid(g.rows, g.cols, [&](int c) { return g.passable(c); });
    std::vector<int> dist(static_cast<size_t>(cells), 99);
    bits.Run(g.sources, seeds, dist.data());
    EXPECT_EQ(dist, reference(g.sources)) << g.rows << " x " << g.cols;
    bits.Run({}, seeds, dist.data());  // the seeds alone
    EXPECT_EQ(dist, reference({})) << g.rows << " x " << g.cols;
  });
}

TEST(GridSearch, BitRowsInAWindowWriteItsDistancesAlone) {
  // RunRowsIn writes the distances of RunRows inside the window and nothing outside it.
  world::BitRowsBfs bits;
  ForRandomGrids([&](const RandomGrid& g, auto& next) {
    const int cells = g.rows * g.cols;
    bits.SetGrid(g.rows, g.cols, [&](int c) { return g.passable(c); });
    std::vector<uint64_t> rows(static_cast<size_t>(g.rows), 0);
    for (const int s : g.sources) rows[static_cast<size_t>(s / g.cols)] |= uint64_t{1} << (s % g.cols);
    std::vector<int> full(static_cast<size_t>(cells));
    bits.RunRows(rows.data(), {}, full.data());
    world::BitRowsBfs::Window w;
    w.row0 = static_cast<int>(next() % static_cast<uint32_t>(g.rows));
    w.row1 = w.row0 + static_cast<int>(next() % 4);
    const int c0 = static_cast<int>(next() % static_cast<uint32_t>(g.cols));
    for (int c = c0; c < std::min(g.cols, c0 + 5); ++c) w.cols |= uint64_t{1} << c;
    std::vector<int> in(static_cast<size_t>(cells), 1234);
    bits.RunRowsIn(rows.data(), {}, in.data(), w);
    for (int c = 0; c < cells; ++c) {
      const int r = c / g.cols;
      const bool inside = r >= w.row0 && r <= w.row1 && (w.cols >> (c % g.cols) & 1) != 0;
      const bool band = r >= w.row0 && r <= w.row1;
      if (inside) {
        EXPECT_EQ(in[static_cast<size_t>(c)], full[static_cast<size_t>(c)]) << c;
      } else if (!band) {
        EXPECT_EQ(in[static_cast<size_t>(c)], 1234) << c;
      }
    }
  });
}

TEST(GridSearch, AContestGivesEachCellToTheNearerSideTiesToOwn) {
  // Contest against two independent searches: a cell is owned exactly where the own sources
  // are at least as near as every rival (or no rival reaches it and the own sources do), at
  // the own distance; the rivals' distances are their own search's.
  world::BitRowsBfs bits;
  ForRandomGrids([&](const RandomGrid& g, auto& next) {
    const int cells = g.rows * g.cols;
    const int own = static_cast<int>(next() % static_cast<uint32_t>(cells));
    auto pass = [&](int, int to) { return g.passable(to); };
    GridBfs me(g.rows, g.cols), them(g.rows, g.cols);
    me.RunFromCells(std::span<const int>(&own, 1), pass);
    them.RunFromCells(g.sources, pass);
    bits.SetGrid(g.rows, g.cols, [&](int c) { return g.passable(c); });
    std::vector<uint64_t> own_rows(static_cast<size_t>(g.rows), 0), rival_rows = own_rows;
    own_rows[static_cast<size_t>(own / g.cols)] |= uint64_t{1} << (own % g.cols);
    for (const int s : g.sources)
      rival_rows[static_cast<size_t>(s / g.cols)] |= uint64_t{1} << (s % g.cols);
    world::BitRowsBfs::Window all{0, g.rows - 1, g.cols == 64 ? ~uint64_t{0} : (uint64_t{1} << g.cols) - 1};
    std::vector<int> own_d(static_cast<size_t>(cells)), rival_d(static_cast<size_t>(cells));
    std::vector<uint64_t> owned(static_cast<size_t>(g.rows)), seen(static_cast<size_t>(g.rows));
    bits.Contest(own_rows.data(), rival_rows.data(), all, own_d.data(), rival_d.data(),
                 owned.data(), seen.data());
    for (int c = 0; c < cells; ++c) {
      const int m = me.dist_at(c), t = them.dist_at(c);
      const bool want_owned = m != world::kUnreached && (t == world::kUnreached || m <= t);
      const bool is_owned = (owned[static_cast<size_t>(c / g.cols)] >> (c % g.cols) & 1) != 0;
      EXPECT_EQ(is_owned, want_owned) << c;
      EXPECT_EQ(own_d[static_cast<size_t>(c)], want_owned ? m : world::kUnreached) << c;
      EXPECT_EQ(rival_d[static_cast<size_t>(c)], t) << c;
      EXPECT_EQ((seen[static_cast<size_t>(c / g.cols)] >> (c % g.cols) & 1) != 0,
                t != world::kUnreached) << c;
    }
  });
}

TEST(GridSearch, MoveBetweenNeighbours) {
  EXPECT_EQ(MoveBetween(P(1, 1), P(0, 1)), Move::kUp);
  EXPECT_EQ(MoveBetween(P(1, 1), P(2, 1)), Move::kDown);
  EXPECT_EQ(MoveBetween(P(1, 1), P(1, 0)), Move::kLeft);
  EXPECT_EQ(MoveBetween(P(1, 1), P(1, 2)), Move::kRight);
}

}  // namespace
}  // namespace sert::planners
