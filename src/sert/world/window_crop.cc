// The window frame on grids over kWindowWholeSide cells a side (world/observation.h; DESIGN.md
// §4 "Window observation"): its searches run on the crop around the UAV that holds both
// windows, the cells left beyond it entering the crop's frontier search at its border at the
// distance a guide of kGuideBlock-cell blocks estimates, so that the cost of a view does not
// grow with the grid while the move scalars still lead to far cells left.
#include <algorithm>
#include <cstring>
#include <span>
#include <vector>

#include "sert/world/grid_search.h"
#include "sert/world/observation.h"
#include "sert/world/window_search.h"

namespace sert::world {

namespace {

using window::kCovered;
using window::kObstacle;
using window::WindowSearch;

// Per-thread scratch of a crop: its CDM, the views it translates, the block guide, the seeds.
struct CropScratch {
  std::vector<uint8_t> cdm;
  Pos others[kMaxUavs];
  Pos targets[kMaxUavs];
  std::vector<uint8_t> block_left, block_open;  // per guide block: a cell left, a cell open
  std::vector<int> block_dist, block_sources;
  std::vector<uint64_t> acc_left, acc_open;  // per block column of one band of rows
  WindowSearch block_search;
  std::vector<BitRowsBfs::Seed> seeds;
  int64_t guide_map = -1;  // the map_id the guide was made from (-1: none)
};

// The side of the crop a frame's windows need: the fine window and every coarse block.
int CropSide(const ObsSpec& f) {
  const int reach = std::max(f.window_radius, f.coarse_radius * f.coarse_block + f.coarse_block);
  return std::max(kWindowCropSide, 2 * reach + 2);
}

// The guide: path distances in guide blocks (kGuideBlock × kGuideBlock cells) from the blocks
// holding a cell left to cover, through blocks holding a cell not known to be an obstacle.
// One pass over the CDM, eight cells per word.
void BlockGuide(const LocalView& v, CropScratch& s) {
  constexpr int G = kGuideBlock;
  static_assert(G == 8, "a guide block's row is one 64-bit word");
  const int brows = (v.rows + G - 1) / G, bcols = (v.cols + G - 1) / G;
  const auto blocks = static_cast<size_t>(brows * bcols);
  if (s.block_left.size() < blocks) {
    s.block_left.resize(blocks);
    s.block_open.resize(blocks);
    s.block_dist.resize(blocks);
    s.block_sources.resize(blocks);
  }
  if (static_cast<int>(s.acc_left.size()) < bcols) {
    s.acc_left.resize(static_cast<size_t>(bcols));
    s.acc_open.resize(static_cast<size_t>(bcols));
  }
  constexpr uint64_t kOnes = 0x0101010101010101ull, kHigh = 0x8080808080808080ull;
  constexpr uint64_t kAllObstacles = kOnes * kObstacle;
  const int words = v.cols / G;  // the blocks whose row is a whole word
  uint64_t* acc_left = s.acc_left.data();
  uint64_t* acc_open = s.acc_open.data();
  for (int br = 0; br < brows; ++br) {
    std::fill_n(acc_left, bcols, uint64_t{0});
    std::fill_n(acc_open, bcols, uint64_t{0});
    for (int r = br * G; r < std::min(v.rows, br * G + G); ++r) {
      const uint8_t* row = v.cdm + static_cast<ptrdiff_t>(r) * v.cols;
      for (int k = 0; k < words; ++k) {
        uint64_t w;
        std::memcpy(&w, row + k * G, sizeof w);
        acc_left[k] |= (w - kOnes) & ~w & kHigh;  // nonzero where a byte is 0: a cell left
        acc_open[k] |= w ^ kAllObstacles;         // nonzero where a byte is not an obstacle
      }
      for (int c = words * G; c < v.cols; ++c) {
        acc_left[words] |= row[c] != kObstacle && row[c] != kCovered ? 1 : 0;
        acc_open[words] |= row[c] != kObstacle ? 1 : 0;
      }
    }
    for (int bc = 0; bc < bcols; ++bc) {
      s.block_left[static_cast<size_t>(br * bcols + bc)] = acc_left[bc] != 0 ? 1 : 0;
      s.block_open[static_cast<size_t>(br * bcols + bc)] = acc_open[bc] != 0 ? 1 : 0;
    }
  }
  // The block search reads its grid as a CDM: open blocks are free, the others obstacles.
  for (size_t b = 0; b < blocks; ++b) s.block_open[b] = s.block_open[b] != 0 ? 0 : kObstacle;
  s.block_search.SetGrid(brows, bcols, s.block_open.data());
  const uint8_t* left = s.block_left.data();
  const uint8_t* open = s.block_open.data();
  s.block_search.RunWhere([&](int b) { return left[b] != 0 && open[b] == 0; },
                          s.block_sources.data(), s.block_dist.data());
}

// Seeds of the crop's frontier search: each crop border cell with a neighbour beyond the crop
// that is not a known obstacle enters at an estimate of the path distance through that
// neighbour to the nearest cell left: 1 when the neighbour is a cell left, else
// 1 + G/2 + G · (the guide's block distance of the neighbour). Sorted by distance.
void CropSeeds(const LocalView& v, int r0, int c0, int rows, int cols, CropScratch& s) {
  // The guide of the last view is this one's where both name one map.
  const bool known = v.map_id >= 0 && v.map_id_cdm == v.cdm;
  if (!known || v.map_id != s.guide_map) BlockGuide(v, s);
  s.guide_map = known ? v.map_id : -1;
  constexpr int G = kGuideBlock;
  const int bcols = (v.cols + G - 1) / G;
  s.seeds.clear();
  auto consider = [&](int cr, int cc, int gr, int gc) {  // crop cell, its neighbour beyond
    if (gr < 0 || gr >= v.rows || gc < 0 || gc >= v.cols) return;
    if (s.cdm[static_cast<size_t>(cr * cols + cc)] == kObstacle) return;
    const uint8_t beyond = v.cdm[gr * v.cols + gc];
    if (beyond == kObstacle) return;
    int d = 1;
    if (beyond == kCovered) {
      const int bd = s.block_dist[static_cast<size_t>((gr / G) * bcols + gc / G)];
      if (bd < 0) return;
      d = 1 + G / 2 + G * bd;
    }
    s.seeds.push_back({cr * cols + cc, d});
  };
  for (int c = 0; c < cols; ++c) {
    consider(0, c, r0 - 1, c0 + c);
    consider(rows - 1, c, r0 + rows, c0 + c);
  }
  for (int r = 0; r < rows; ++r) {
    consider(r, 0, r0 + r, c0 - 1);
    consider(r, cols - 1, r0 + r, c0 + cols);
  }
  std::sort(s.seeds.begin(), s.seeds.end(),
            [](const BitRowsBfs::Seed& a, const BitRowsBfs::Seed& b) { return a.dist < b.dist; });
}

}  // namespace

void EncodeWindow(const LocalView& v, float* out) {
  const int side = CropSide(v.frame);
  if ((v.rows <= kWindowWholeSide && v.cols <= kWindowWholeSide) ||
      side > BitRowsBfs::kMaxCols) {
    window::EncodeOn(v, {}, out);
    return;
  }
  // The crop: side × side cells (fewer where the grid is narrower) centred on the UAV and
  // moved inside the grid; it holds every cell of the fine and coarse windows on the grid.
  thread_local CropScratch s;
  const int rows = std::min(side, v.rows), cols = std::min(side, v.cols);
  const int r0 = std::clamp(v.self.row - side / 2, 0, v.rows - rows);
  const int c0 = std::clamp(v.self.col - side / 2, 0, v.cols - cols);
  s.cdm.resize(static_cast<size_t>(side * side));
  s.seeds.reserve(static_cast<size_t>(4 * side));  // every border cell, at most
  for (int r = 0; r < rows; ++r) {
    std::copy_n(v.cdm + (r0 + r) * v.cols + c0, cols, s.cdm.begin() + r * cols);
  }
  auto inside = [&](Pos p) { return p.row >= r0 && p.row < r0 + rows && p.col >= c0 &&
                                    p.col < c0 + cols; };
  auto local = [&](Pos p) {
    return Pos{static_cast<int16_t>(p.row - r0), static_cast<int16_t>(p.col - c0)};
  };
  LocalView cv = v;
  cv.rows = rows;
  cv.cols = cols;
  cv.cdm = s.cdm.data();
  cv.self = local(v.self);
  cv.num_others = 0;
  for (int k = 0; k < v.num_others; ++k) {
    if (inside(v.others[k])) s.others[cv.num_others++] = local(v.others[k]);
  }
  cv.others = s.others;
  cv.num_targets = 0;
  for (int k = 0; k < v.num_targets; ++k) {
    if (inside(v.targets[k])) s.targets[cv.num_targets++] = local(v.targets[k]);
  }
  cv.targets = s.targets;
  cv.target_from = nullptr;  // not read by the encoding
  CropSeeds(v, r0, c0, rows, cols, s);
  window::EncodeOn(cv, s.seeds, out);
}

}  // namespace sert::world
