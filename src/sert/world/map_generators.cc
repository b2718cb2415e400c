// Layout generators (see map_generators.h).
#include "sert/world/map_generators.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sert/core/error.h"

namespace sert::world {

namespace {

int Draw(Rng& rng, int lo, int hi) {  // uniform in [lo, hi]
  return lo + static_cast<int>(rng.UniformInt(static_cast<uint32_t>(hi - lo + 1)));
}

void Block(GridMap& map, int r, int c) {
  if (r >= 0 && c >= 0 && r < map.rows() && c < map.cols()) {
    map.SetBlocked({static_cast<int16_t>(r), static_cast<int16_t>(c)}, true);
  }
}
void Open(GridMap& map, int r, int c) {
  if (r >= 0 && c >= 0 && r < map.rows() && c < map.cols()) {
    map.SetBlocked({static_cast<int16_t>(r), static_cast<int16_t>(c)}, false);
  }
}
bool FreeAt(const GridMap& map, int r, int c) {
  return r >= 0 && c >= 0 && r < map.rows() && c < map.cols() &&
         !map.Blocked({static_cast<int16_t>(r), static_cast<int16_t>(c)});
}

// ---- rooms: recursive division ----
struct Region {
  int r0, c0, r1, c1;  // inclusive
};

void Rooms(GridMap& map, double density, Rng& rng) {
  if (density <= 0) return;
  // Rooms of m to 2m cells, walls between them both ways: measured, about 0.55 / m of the
  // cells (rooms of 2 cells, the smallest, block about 0.27).
  const int m = std::clamp(static_cast<int>(std::lround(0.55 / density)), 2, 1000);
  std::vector<Region> todo = {{0, 0, map.rows() - 1, map.cols() - 1}};
  while (!todo.empty()) {
    const Region g = todo.back();
    todo.pop_back();
    const int h = g.r1 - g.r0 + 1, w = g.c1 - g.c0 + 1;
    const bool can_h = h >= 2 * m + 1, can_v = w >= 2 * m + 1;
    if (!can_h && !can_v) continue;
    const bool horizontal = can_h && (!can_v || h > w || (h == w && rng.UniformInt(2) == 0));
    // A wall whose ends would close a door of the walls around it is moved (a few tries).
    int at = -1;
    for (int attempt = 0; attempt < 8 && at < 0; ++attempt) {
      const int k = horizontal ? Draw(rng, g.r0 + m, g.r1 - m) : Draw(rng, g.c0 + m, g.c1 - m);
      const bool blocks_door = horizontal ? FreeAt(map, k, g.c0 - 1) || FreeAt(map, k, g.c1 + 1)
                                          : FreeAt(map, g.r0 - 1, k) || FreeAt(map, g.r1 + 1, k);
      if (!blocks_door) at = k;
    }
    if (at < 0) continue;
    const int span = horizontal ? w : h;
    for (int t = 0; t < span; ++t) {
      horizontal ? Block(map, at, g.c0 + t) : Block(map, g.r0 + t, at);
    }
    for (int d = 0; d < (span > 12 ? 2 : 1); ++d) {
      const int t = Draw(rng, 0, span - 1);
      horizontal ? Open(map, at, g.c0 + t) : Open(map, g.r0 + t, at);
    }
    if (horizontal) {
      todo.push_back({g.r0, g.c0, at - 1, g.c1});
      todo.push_back({at + 1, g.c0, g.r1, g.c1});
    } else {
      todo.push_back({g.r0, g.c0, g.r1, at - 1});
      todo.push_back({g.r0, at + 1, g.r1, g.c1});
    }
  }
}

// ---- offices: double rows of offices between corridors ----
// A band is a wall, `depth` rows of offices, a wall they share back to back, `depth` rows more
// and a wall; walls across it every `width` + 1 columns split it into offices, each with a door
// onto the corridor above or below it. Bands lie `corridor` rows apart inside a free margin of
// one cell, whose ring joins the corridors.
struct OfficePlan {
  int depth, width, corridor, bands;
};

int OfficeCells(const OfficePlan& p, int cols) {  // blocked cells of the plan, mean shift
  const int inner = cols - 2;
  const int span = inner - 2 - p.width - p.width / 2;  // where walls across the band may stand
  const int splits = span < 0 ? 0 : span / (p.width + 1) + 1;
  return p.bands * (3 * inner + 2 * p.depth * splits - 2 * (splits + 1));
}

void Offices(GridMap& map, double density, Rng& rng) {
  if (density <= 0 || map.rows() < 7 || map.cols() < 5) return;
  // The plan nearest the target on this grid, counted exactly before any cell is drawn.
  OfficePlan plan{1, 2, 1, 0};
  double best = 1e9;
  const double cells = static_cast<double>(map.rows()) * map.cols();
  for (int depth = 1; depth <= 4; ++depth) {
    const int band = 2 * depth + 3;
    for (int corridor = 1; corridor <= 24; ++corridor) {
      const int bands = (map.rows() - 2 + corridor) / (band + corridor);
      if (bands < 1) continue;
      for (int width = 2; width <= 6; ++width) {
        const OfficePlan p{depth, width, corridor, bands};
        const double d = OfficeCells(p, map.cols()) / cells;
        if (std::abs(d - density) < best - 1e-9) {
          best = std::abs(d - density);
          plan = p;
        }
      }
    }
  }
  const int band = 2 * plan.depth + 3;
  const int used = plan.bands * band + (plan.bands - 1) * plan.corridor;
  int r0 = 1 + Draw(rng, 0, map.rows() - 2 - used);  // the spare rows above or below
  const int c0 = 1, c1 = map.cols() - 2;
  for (int b = 0; b < plan.bands; ++b, r0 += band + plan.corridor) {
    const int mid = r0 + plan.depth + 1, r1 = r0 + band - 1;
    for (int c = c0; c <= c1; ++c) {
      Block(map, r0, c);
      Block(map, mid, c);
      Block(map, r1, c);
    }
    // Walls across the band, shifted per band; the offices at either end may be wider.
    const int shift = Draw(rng, 0, plan.width);
    std::vector<int> walls;
    for (int c = c0 + plan.width + shift; c < c1 - 1; c += plan.width + 1) walls.push_back(c);
    for (int c : walls) {
      for (int r = r0 + 1; r < r1; ++r) {
        if (r != mid) Block(map, r, c);
      }
    }
    // One door per office, top offices onto the corridor above, bottom ones below.
    walls.push_back(c1 + 1);
    int start = c0;
    for (int c : walls) {
      Open(map, r0, Draw(rng, start, c - 1));
      Open(map, r1, Draw(rng, start, c - 1));
      start = c + 1;
    }
  }
}

// ---- shelves: a warehouse ----
void Shelves(GridMap& map, double density, Rng& rng) {
  if (density <= 0) return;
  // Shelves one cell deep with `aisle`-wide aisles and runs of `run` cells with cross aisles of
  // one cell block run / (run + 1) / (aisle + 1) of the floor: the pair nearest the target.
  int aisle = 1, run = 4;
  double best = 1e9;
  for (int a = 1; a <= 6; ++a) {
    for (int l = 2; l <= 12; ++l) {
      // The free margin around the floor takes about a tenth of a small grid.
      const double d = 0.9 * static_cast<double>(l) / (l + 1) / (a + 1);
      if (std::abs(d - density) < best) {
        best = std::abs(d - density);
        aisle = a;
        run = l;
      }
    }
  }
  const int shift = Draw(rng, 0, run);  // where the first run starts along a row
  for (int r = 1 + Draw(rng, 0, aisle - 1); r < map.rows() - 1; r += aisle + 1) {
    for (int c = 1; c < map.cols() - 1; ++c) {
      if ((c + shift) % (run + 1) != 0) Block(map, r, c);
    }
  }
}

// ---- blocks: buildings on a street grid ----
void Blocks(GridMap& map, double density, Rng& rng) {
  if (density <= 0) return;
  // Buildings of side b on lots of side b + street block about b² / (b + street)² of the
  // cells: the pair nearest the target (wider streets for lower densities).
  // Among equally near pairs the largest buildings, with lots of at most half the grid.
  int side = 1, street = 1;
  double best = 1e9;
  const int max_lot = std::max(2, std::min(map.rows(), map.cols()) / 2);
  for (int b = 10; b >= 1; --b) {
    for (int st = 4; st >= 1; --st) {
      if (b + st > max_lot) continue;
      const double d = static_cast<double>(b * b) / ((b + st) * (b + st));
      if (std::abs(d - density) < best - 1e-9) {
        best = std::abs(d - density);
        side = b;
        street = st;
      }
    }
  }
  const int lot = side + street;
  const int r_shift = Draw(rng, 0, lot - 1), c_shift = Draw(rng, 0, lot - 1);
  for (int lr = -r_shift; lr < map.rows(); lr += lot) {
    for (int lc = -c_shift; lc < map.cols(); lc += lot) {
      // Each building fills its lot but for the street, one cell shorter now and then.
      const int h = side - (side > 1 && rng.UniformInt(3) == 0 ? 1 : 0);
      const int w = side - (side > 1 && rng.UniformInt(3) == 0 ? 1 : 0);
      for (int r = lr + street; r < lr + street + h; ++r) {
        for (int c = lc + street; c < lc + street + w; ++c) Block(map, r, c);
      }
    }
  }
}

// ---- caves: cellular automata ----
void Caves(GridMap& map, double density, Rng& rng) {
  if (density <= 0) return;
  // The 4-5 rule shrinks a sparse random fill and grows a dense one: the fill that gives the
  // target, interpolated in a table measured on 15 x 15 to 40 x 40 grids (fill, density).
  constexpr double kTable[][2] = {{0.30, 0.0},   {0.35, 0.044}, {0.40, 0.106}, {0.42, 0.139},
                                  {0.44, 0.185}, {0.46, 0.246}, {0.48, 0.303}, {0.50, 0.375}};
  double fill = 0.50;
  for (size_t k = 1; k < std::size(kTable); ++k) {
    if (density <= kTable[k][1]) {
      const double t = (density - kTable[k - 1][1]) / (kTable[k][1] - kTable[k - 1][1]);
      fill = kTable[k - 1][0] + t * (kTable[k][0] - kTable[k - 1][0]);
      break;
    }
  }
  const int rows = map.rows(), cols = map.cols();
  std::vector<uint8_t> wall(static_cast<size_t>(rows * cols)), next(wall.size());
  for (auto& x : wall) x = rng.Uniform() < fill ? 1 : 0;
  for (int round = 0; round < 4; ++round) {
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        int n = 0;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if ((dr != 0 || dc != 0) && rr >= 0 && cc >= 0 && rr < rows && cc < cols)
              n += wall[static_cast<size_t>(rr * cols + cc)];
          }
        }
        const uint8_t w = wall[static_cast<size_t>(r * cols + c)];
        next[static_cast<size_t>(r * cols + c)] = (w != 0 && n >= 4) || (w == 0 && n >= 5) ? 1 : 0;
      }
    }
    wall.swap(next);
  }
  for (int k = 0; k < rows * cols; ++k) {
    if (wall[static_cast<size_t>(k)] != 0) map.SetBlocked(map.At(k), true);
  }
}

// ---- crops of a sample map ----
void Crop(GridMap& map, const GridMap& source, Rng& rng) {
  const int r0 = Draw(rng, 0, source.rows() - map.rows());
  const int c0 = Draw(rng, 0, source.cols() - map.cols());
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) {
      if (source.Blocked({static_cast<int16_t>(r0 + r), static_cast<int16_t>(c0 + c)})) {
        Block(map, r, c);
      }
    }
  }
}

}  // namespace

MapGenerator ParseMapGenerator(const std::string& name) {
  const auto& names = kMapGeneratorNames;
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<MapGenerator>(k);
  }
  ThrowInput("unknown map.generator '{}'", name);
}

int KeepLargestFreeRegion(GridMap& map) {
  const int cells = map.size();
  std::vector<int> label(static_cast<size_t>(cells), -1), queue(static_cast<size_t>(cells));
  int best = -1, best_size = 0, next = 0;
  for (int s = 0; s < cells; ++s) {
    if (map.BlockedAt(s) || label[static_cast<size_t>(s)] >= 0) continue;
    int head = 0, tail = 0, size = 0;
    queue[static_cast<size_t>(tail++)] = s;
    label[static_cast<size_t>(s)] = next;
    while (head < tail) {
      const int k = queue[static_cast<size_t>(head++)];
      ++size;
      const Pos p = map.At(k);
      for (Move m : kAllMoves) {
        const Pos q = Apply(p, m);
        if (!map.InBounds(q) || map.Blocked(q)) continue;
        const int j = map.Index(q);
        if (label[static_cast<size_t>(j)] >= 0) continue;
        label[static_cast<size_t>(j)] = next;
        queue[static_cast<size_t>(tail++)] = j;
      }
    }
    if (size > best_size) {
      best = next;
      best_size = size;
    }
    ++next;
  }
  for (int k = 0; k < cells; ++k) {
    if (!map.BlockedAt(k) && label[static_cast<size_t>(k)] != best) map.SetBlocked(map.At(k), true);
  }
  return best_size;
}

GridMap GenerateLayout(MapGenerator kind, int rows, int cols, double density, Rng& rng,
                       const GridMap* source) {
  GridMap map(rows, cols);
  if (kind == MapGenerator::kMixed) {
    // none, rooms, offices, shelves, blocks, caves: the enum's first six.
    kind = static_cast<MapGenerator>(rng.UniformInt(6));
  }
  switch (kind) {
    case MapGenerator::kMixed:
      break;
    case MapGenerator::kNone:
      break;
    case MapGenerator::kRooms:
      Rooms(map, density, rng);
      break;
    case MapGenerator::kOffices:
      Offices(map, density, rng);
      break;
    case MapGenerator::kShelves:
      Shelves(map, density, rng);
      break;
    case MapGenerator::kBlocks:
      Blocks(map, density, rng);
      break;
    case MapGenerator::kCaves:
      Caves(map, density, rng);
      break;
    case MapGenerator::kCrops:
      SERT_CHECK(source != nullptr && source->rows() >= rows && source->cols() >= cols);
      Crop(map, *source, rng);
      break;
  }
  KeepLargestFreeRegion(map);
  return map;
}

}  // namespace sert::world
