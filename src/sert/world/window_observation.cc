// The window frame of the local observation (world/observation.h; DESIGN.md §4, "Window
// observation", beyond the paper's §3.2.1 planes; after Theile et al.'s local + global maps and
// Jonnarth et al.'s egocentric multi-scale maps): a fine window of the grid around the UAV with the
// path distance to the nearest cell left to cover and the UAV's share of the work left (a Voronoi
// split by path distance), a coarse window of blocks, and per move whether it leads nearer. Its
// size does not depend on the grid. Its searches are those of world/grid_search.h: bit-parallel
// (BitRowsBfs: the frontier search, the UAV's contest with the others for its share, the search
// from its share) on grids of at most 64 columns, GridBfs on wider ones; grids over
// kWindowWholeSide a side are searched on a crop (window_crop.cc).
#include <algorithm>
#include <cstring>
#include <span>
#include <vector>

#include "sert/core/error.h"
#include "sert/world/grid_search.h"
#include "sert/world/observation.h"
#include "sert/world/window_search.h"

namespace sert::world {

namespace {

using window::kCovered;
using window::kObstacle;
using window::WindowSearch;

// Per-thread scratch of the window frame (grown once, then reused: no allocation per call).
struct WindowScratch {
  std::vector<int> dist;          // to the nearest cell left to cover
  std::vector<int> mine;          // to the nearest cell of the UAV's own share
  std::vector<int> self;          // from the UAV
  std::vector<int> other;         // from the nearest other UAV
  std::vector<int> sources;       // of one search (its first entries)
  std::vector<int> left_sum;      // (rows + 1) × (cols + 1) summed-area table of cells left
  std::vector<int> obstacle_sum;  // and of known obstacles
  WindowSearch search;
};
WindowScratch& Scratch(int rows, int cols) {
  thread_local WindowScratch s;
  const int cells = rows * cols;
  if (static_cast<int>(s.dist.size()) < cells) {
    for (auto* v : {&s.dist, &s.mine, &s.self, &s.other, &s.sources})
      v->resize(static_cast<size_t>(cells));
  }
  const auto sums = static_cast<size_t>((rows + 1) * (cols + 1));
  if (s.left_sum.size() < sums) {
    s.left_sum.resize(sums);
    s.obstacle_sum.resize(sums);
  }
  return s;
}

// Path distances from the UAV (`self`) and from the nearest other UAV it knows of (`other`).
void UavDistances(const LocalView& v, WindowScratch& s) {
  const int here = v.self.row * v.cols + v.self.col;
  s.search.Run(std::span<const int>(&here, 1), s.self.data());
  int* sources = s.sources.data();
  for (int k = 0; k < v.num_others; ++k) sources[k] = v.others[k].row * v.cols + v.others[k].col;
  s.search.Run({sources, static_cast<size_t>(v.num_others)}, s.other.data());
}

// Share of a cell left to cover: +1 the UAV is strictly nearer, −1 another is, 0 a tie.
int Share(const WindowScratch& s, int c) {
  const int me = s.self[static_cast<size_t>(c)], them = s.other[static_cast<size_t>(c)];
  if (me < 0) return them < 0 ? 0 : -1;
  if (them < 0 || me < them) return 1;
  return me == them ? 0 : -1;
}

}  // namespace

void window::EncodeOn(const LocalView& v, std::span<const BitRowsBfs::Seed> seeds, float* out) {
  const int R = v.frame.window_radius;
  const int fine = 2 * R + 1;
  const int fcells = fine * fine;
  const int C = v.frame.coarse_radius;
  const int B = v.frame.coarse_block;
  const int coarse = 2 * C + 1;
  const int ccells = coarse * coarse;
  const int total = LocalObsSize(v.rows, v.cols, v.frame);
  std::fill(out, out + total, 0.0f);
  WindowScratch& scratch = Scratch(v.rows, v.cols);
  int* dist = scratch.dist.data();
  scratch.search.SetGrid(v.rows, v.cols, v.cdm);
  // Only the fine window reads these distances (the move scalars read the UAV's neighbours).
  BitRowsBfs::Window window{v.self.row - R, v.self.row + R, 0};
  for (int c = std::max(0, v.self.col - R); c <= std::min(v.cols - 1, v.self.col + R); ++c)
    window.cols |= uint64_t{1} << (c & 63);
  // From the cells left, and with `seeds` from those beyond a crop (window_crop.cc).
  scratch.search.RunFromLeft(scratch.sources.data(), dist, seeds, window);
  // Distances to the nearest cell of the UAV's own share (ties included); where it has none,
  // to any cell left. Only the move scalars read `mine`, at the UAV and its neighbours.
  const int* mine = scratch.mine.data();
  const int here = v.self.row * v.cols + v.self.col;
  if (scratch.search.bits()) {
    int* sources = scratch.sources.data();
    for (int k = 0; k < v.num_others; ++k) sources[k] = v.others[k].row * v.cols + v.others[k].col;
    BitRowsBfs::Window near{v.self.row - 1, v.self.row + 1, 0};
    for (int c = std::max(0, v.self.col - 1); c <= std::min(v.cols - 1, v.self.col + 1); ++c)
      near.cols |= uint64_t{1} << c;
    if (!scratch.search.ShareSplit(here, {sources, static_cast<size_t>(v.num_others)}, window,
                                   scratch.self.data(), scratch.other.data(), near,
                                   scratch.mine.data())) {
      mine = dist;
    }
  } else {
    UavDistances(v, scratch);
    const int cells = v.rows * v.cols;
    const uint8_t* cdm = v.cdm;
    auto own = [&](int c) {
      return cdm[c] != kObstacle && cdm[c] != kCovered && Share(scratch, c) >= 0;
    };
    bool any = false;
    for (int c = 0; c < cells && !any; ++c) any = own(c);
    if (!any) {
      mine = dist;
    } else {
      scratch.search.RunWhere(own, scratch.sources.data(), scratch.mine.data(), here);
    }
  }
  auto on_grid = [&](int r, int c) { return r >= 0 && r < v.rows && c >= 0 && c < v.cols; };

  // Fine window: window cell (wr, wc) is grid cell (self.row + wr − R, self.col + wc − R).
  const int r0 = v.self.row - R, c0 = v.self.col - R;
  for (int wr = 0; wr < fine; ++wr) {
    const int r = r0 + wr;
    if (r < 0 || r >= v.rows) continue;
    for (int wc = 0; wc < fine; ++wc) {
      const int c = c0 + wc;
      if (c < 0 || c >= v.cols) continue;
      const int w = wr * fine + wc;
      const int g = r * v.cols + c;
      out[w] = 1.0f;
      if (v.cdm[g] == kCovered) out[3 * fcells + w] = 1.0f;
      if (v.cdm[g] == kObstacle) {
        out[4 * fcells + w] = 1.0f;
      } else if (dist[g] >= 0) {
        out[5 * fcells + w] = std::max(0.0f, 1.0f - static_cast<float>(dist[g]) / kFrontierScale);
        if (v.cdm[g] != kCovered) out[6 * fcells + w] = static_cast<float>(Share(scratch, g));
      }
    }
  }
  auto fine_at = [&](int plane, Pos p) -> float* {
    const int wr = p.row - r0, wc = p.col - c0;
    if (wr < 0 || wr >= fine || wc < 0 || wc >= fine) return nullptr;
    return out + plane * fcells + wr * fine + wc;
  };
  for (int k = 0; k < v.num_others; ++k) {
    if (float* f = fine_at(1, v.others[k])) *f += 1.0f;
  }
  for (int k = 0; k < v.num_targets; ++k) {
    if (float* f = fine_at(2, v.targets[k])) *f += 1.0f;
  }

  // Coarse window: block (br, bc) covers rows self.row + (br − C)·B − B/2 … + B − 1.
  float* cout = out + kWindowPlanes * fcells;
  const float inv = 1.0f / static_cast<float>(B * B);
  const int cr0 = v.self.row - C * B - B / 2, cc0 = v.self.col - C * B - B / 2;
  // Counts per block from summed-area tables of the cells left and the known obstacles over
  // the coarse window's cells on the grid: a block's cells off the grid count as blocked. O(1)
  // per block instead of B² cell reads (on 5 × 5 nearly every one of the 729 cells of a
  // 9 × 9 × 3 × 3 window is off the grid).
  {
    const int ra0 = std::clamp(cr0, 0, v.rows), rb0 = std::clamp(cr0 + coarse * B, 0, v.rows);
    const int ca0 = std::clamp(cc0, 0, v.cols), cb0 = std::clamp(cc0 + coarse * B, 0, v.cols);
    const int w = cb0 - ca0 + 1;  // the tables' rows [ra0, rb0] and columns [ca0, cb0]
    int* left_sum = scratch.left_sum.data();
    int* obst_sum = scratch.obstacle_sum.data();
    std::fill_n(left_sum, w, 0);
    std::fill_n(obst_sum, w, 0);
    for (int r = ra0; r < rb0; ++r) {
      int row_left = 0, row_obst = 0;
      const int t = r - ra0 + 1;
      left_sum[t * w] = 0;
      obst_sum[t * w] = 0;
      for (int c = ca0; c < cb0; ++c) {
        const uint8_t cell = v.cdm[r * v.cols + c];
        row_obst += cell == kObstacle ? 1 : 0;
        row_left += cell != kObstacle && cell != kCovered ? 1 : 0;
        left_sum[t * w + c - ca0 + 1] = left_sum[(t - 1) * w + c - ca0 + 1] + row_left;
        obst_sum[t * w + c - ca0 + 1] = obst_sum[(t - 1) * w + c - ca0 + 1] + row_obst;
      }
    }
    auto rect = [&](const int* sum, int ra, int rb, int ca, int cb) {
      ra -= ra0, rb -= ra0, ca -= ca0, cb -= ca0;
      return sum[rb * w + cb] - sum[ra * w + cb] - sum[rb * w + ca] + sum[ra * w + ca];
    };
    for (int br = 0; br < coarse; ++br) {
      const int ra = std::clamp(cr0 + br * B, 0, v.rows);
      const int rb = std::clamp(cr0 + br * B + B, 0, v.rows);
      for (int bc = 0; bc < coarse; ++bc) {
        const int ca = std::clamp(cc0 + bc * B, 0, v.cols);
        const int cb = std::clamp(cc0 + bc * B + B, 0, v.cols);
        int left = 0, blocked = B * B;
        if (ra < rb && ca < cb) {
          left = rect(left_sum, ra, rb, ca, cb);
          blocked = B * B - (rb - ra) * (cb - ca) + rect(obst_sum, ra, rb, ca, cb);
        }
        const int b = br * coarse + bc;
        cout[b] = static_cast<float>(left) * inv;
        cout[ccells + b] = static_cast<float>(blocked) * inv;
      }
    }
  }
  for (int k = 0; k < v.num_others; ++k) {
    const int dr = v.others[k].row - cr0, dc = v.others[k].col - cc0;
    if (dr < 0 || dc < 0) continue;
    const int br = dr / B, bc = dc / B;
    if (br < coarse && bc < coarse) cout[2 * ccells + br * coarse + bc] += 1.0f;
  }

  // Scalars.
  float* sc = cout + kCoarsePlanes * ccells;
  sc[0] = v.endurance_left;
  sc[1] = v.connected ? 1.0f : 0.0f;
  // Per move: does it lead nearer the nearest cell of `d` (distances to a target set)?
  auto progress = [&](const int* d, float* at) {
    const int here = d[v.self.row * v.cols + v.self.col];
    for (Move m : kAllMoves) {
      const Pos q = Apply(v.self, m);
      float p = -1.0f;
      if (on_grid(q.row, q.col)) {
        const int dq = d[q.row * v.cols + q.col];
        if (dq >= 0 && here >= 0) p = dq < here ? 1.0f : (dq == here ? 0.0f : -1.0f);
        if (here < 0 && v.cdm[q.row * v.cols + q.col] != kObstacle) p = 0.0f;
      }
      at[static_cast<int>(m)] = p;
    }
  };
  progress(dist, sc + kWindowNearestMoves);
  progress(mine, sc + kWindowShareMoves);
  if (v.frame.idle_input) {
    sc[kWindowScalars] = std::min(1.0f, static_cast<float>(v.idle_steps) / kIdleScale);
  }
}

void EncodeWindowWholeGrid(const LocalView& v, float* out) { window::EncodeOn(v, {}, out); }

void FrontierDistances(int rows, int cols, const uint8_t* cdm, int* dist) {
  WindowSearch search;
  std::vector<int> sources(static_cast<size_t>(rows * cols));
  search.SetGrid(rows, cols, cdm);
  search.RunFromLeft(sources.data(), dist, {});
}

}  // namespace sert::world
