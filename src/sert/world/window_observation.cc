// The window frame of the local observation (world/observation.h; DESIGN.md §4, "Window
// observation", beyond the paper's §3.2.1 planes; after Theile et al.'s local + global maps and
// Jonnarth et al.'s egocentric multi-scale maps): a fine window of the grid around the UAV with the
// path distance to the nearest cell left to cover and the UAV's share of the work left (a Voronoi
// split by path distance), a coarse window of blocks, and per move whether it leads nearer. Its
// size does not depend on the grid. Its four searches per encoding are the grid search of
// world/grid_search.h: BitRowsBfs on grids of at most 64 columns, GridBfs on wider ones.
#include <algorithm>
#include <cstring>
#include <span>
#include <vector>

#include "sert/core/error.h"
#include "sert/world/grid_search.h"
#include "sert/world/observation.h"

namespace sert::world {

namespace {
constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);

// Path distances through the cells of one CDM not known to be obstacles: BitRowsBfs where the
// grid has at most 64 columns, GridBfs beyond (the same distances either way).
class WindowSearch {
 public:
  void SetGrid(int rows, int cols, const uint8_t* cdm) {
    cdm_ = cdm;
    bits_ok_ = cols <= BitRowsBfs::kMaxCols;
    if (bits_ok_) {
      rows_.resize(std::max(rows_.size(), static_cast<size_t>(rows)));
      for (int r = 0; r < rows; ++r) rows_[static_cast<size_t>(r)] = ~EqualBits(cdm + r * cols, cols, kObstacle);
      bits_.SetGridRows(rows, cols, rows_.data());
    } else if (bfs_.rows() != rows || bfs_.cols() != cols) {
      bfs_.Resize(rows, cols);
    }
  }

  // dist[c] from the nearest of `sources` (cell indices), kUnreached where none reaches; with
  // `stop_near` >= 0 only the distances at that cell and its four neighbours are promised.
  void Run(std::span<const int> sources, int* dist, int stop_near = -1,
           std::span<const BitRowsBfs::Seed> seeds = {}) {
    if (bits_ok_) {
      bits_.Run(sources, seeds, dist, stop_near);
      return;
    }
    SERT_CHECK(seeds.empty());  // crops are searched bit-parallel
    const uint8_t* cdm = cdm_;
    bfs_.RunFromCells(sources, [cdm](int, int to) { return cdm[to] != kObstacle; });
    std::copy(bfs_.distances().begin(), bfs_.distances().end(), dist);
  }

  bool bits() const { return bits_ok_; }

  // Bit-parallel only: the UAV at cell `self` against the other UAVs at `others`
  // (BitRowsBfs::Contest): self_dist and other_dist inside `window`, and `mine` inside `near`,
  // the distances from the cells left to cover of the UAV's share (nearer it than every
  // other, ties included). Returns false, leaving `mine`, when the UAV has no such cell.
  bool ShareSplit(int self, std::span<const int> others, const BitRowsBfs::Window& window,
                  int* self_dist, int* other_dist, const BitRowsBfs::Window& near, int* mine) {
    const int rows = bits_.rows(), cols = bits_.cols();
    for (auto* v : {&own_, &rival_, &owned_, &rival_seen_})
      v->resize(std::max(v->size(), static_cast<size_t>(rows)));
    std::fill_n(own_.begin(), rows, uint64_t{0});
    std::fill_n(rival_.begin(), rows, uint64_t{0});
    own_[static_cast<size_t>(self / cols)] |= uint64_t{1} << (self % cols);
    for (const int o : others) rival_[static_cast<size_t>(o / cols)] |= uint64_t{1} << (o % cols);
    bits_.Contest(own_.data(), rival_.data(), window, self_dist, other_dist, owned_.data(),
                  rival_seen_.data());
    bool any = false;
    for (int r = 0; r < rows; ++r) {
      const auto k = static_cast<size_t>(r);
      own_[k] = (owned_[k] | ~rival_seen_[k]) & EqualBits(cdm_ + r * cols, cols, 0);
      any |= own_[k] != 0;
    }
    if (any) bits_.RunRowsIn(own_.data(), {}, mine, near);
    return any;
  }

  // dist[c] from the cells c where is_source(c); stop_near as in Run.
  template <class IsSource>
  void RunWhere(IsSource&& is_source, int* sources, int* dist, int stop_near = -1) {
    const int rows = bits_ok_ ? bits_.rows() : bfs_.rows();
    const int cols = bits_ok_ ? bits_.cols() : bfs_.cols();
    if (bits_ok_) {
      for (int r = 0; r < rows; ++r) {
        uint64_t bits = 0;
        for (int k = 0; k < cols; ++k) bits |= static_cast<uint64_t>(is_source(r * cols + k)) << k;
        rows_[static_cast<size_t>(r)] = bits;
      }
      bits_.RunRows(rows_.data(), {}, dist, stop_near);
      return;
    }
    int n = 0;
    for (int c = 0; c < rows * cols; ++c) {
      if (is_source(c)) sources[n++] = c;
    }
    Run({sources, static_cast<size_t>(n)}, dist, stop_near);
  }

  // dist[c] from the cells left to cover (neither covered nor known obstacles) and `seeds`.
  // With `window` (row1 >= row0), dist is wanted only inside it (BitRowsBfs::RunRowsIn).
  void RunFromLeft(int* sources, int* dist, std::span<const BitRowsBfs::Seed> seeds,
                   const BitRowsBfs::Window& window = {}) {
    const int rows = bits_ok_ ? bits_.rows() : bfs_.rows();
    const int cols = bits_ok_ ? bits_.cols() : bfs_.cols();
    if (bits_ok_) {
      for (int r = 0; r < rows; ++r) rows_[static_cast<size_t>(r)] = EqualBits(cdm_ + r * cols, cols, 0);
      if (window.row1 >= window.row0) {
        bits_.RunRowsIn(rows_.data(), seeds, dist, window);
      } else {
        bits_.RunRows(rows_.data(), seeds, dist);
      }
      return;
    }
    int n = 0;
    for (int c = 0; c < rows * cols; ++c) {
      if (cdm_[c] != kObstacle && cdm_[c] != kCovered) sources[n++] = c;
    }
    Run({sources, static_cast<size_t>(n)}, dist, -1, seeds);
  }

 private:
  const uint8_t* cdm_ = nullptr;
  bool bits_ok_ = true;
  BitRowsBfs bits_;
  std::vector<uint64_t> rows_;  // one word per row: passable cells, then sources
  std::vector<uint64_t> own_, rival_, owned_, rival_seen_;  // ShareSplit's rows
  GridBfs bfs_;
};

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

// Distances from every cell to the nearest cell not known to be covered (nor an obstacle);
// with `seeds`, also from the cells left beyond a crop (CropSeeds).
void FrontierSearch(WindowSearch& search, int* sources, int* dist,
                    std::span<const BitRowsBfs::Seed> seeds = {},
                    const BitRowsBfs::Window& window = {}) {
  search.RunFromLeft(sources, dist, seeds, window);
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

// The window frame of `v` with the searches on v's grid (the whole grid, or a crop of it
// with `seeds` on the crop's border).
void EncodeWindowOn(const LocalView& v, std::span<const BitRowsBfs::Seed> seeds, float* out) {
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
  FrontierSearch(scratch.search, scratch.sources.data(), dist, seeds, window);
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
  progress(dist, sc + 2);
  progress(mine, sc + 6);
}

namespace {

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
    EncodeWindowOn(v, {}, out);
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
  EncodeWindowOn(cv, s.seeds, out);
}

void EncodeWindowWholeGrid(const LocalView& v, float* out) { EncodeWindowOn(v, {}, out); }

void FrontierDistances(int rows, int cols, const uint8_t* cdm, int* dist) {
  WindowSearch search;
  std::vector<int> sources(static_cast<size_t>(rows * cols));
  search.SetGrid(rows, cols, cdm);
  FrontierSearch(search, sources.data(), dist);
}

}  // namespace sert::world
