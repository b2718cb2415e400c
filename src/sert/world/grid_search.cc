// Breadth-first search on the grid (see grid_search.h).
#include "sert/world/grid_search.h"

#include <algorithm>
#include <bit>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sert/core/error.h"

namespace sert::world {

void GridBfs::Resize(int rows, int cols) {
  rows_ = rows;
  cols_ = cols;
  const auto cells = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  dist_.assign(cells, kUnreached);
  queue_.assign(cells, 0);
  parent_move_.assign(cells, kSource);
  reached_ = 0;
}

namespace {

// The cell a move came from, given the cell it entered.
int Back(int index, int move, int cols) {
  switch (static_cast<Move>(move)) {
    case Move::kUp:
      return index + cols;
    case Move::kDown:
      return index - cols;
    case Move::kLeft:
      return index + 1;
    case Move::kRight:
      return index - 1;
  }
  return index;
}

// One bit-parallel BFS layer: next[r] for the rows r in [a, b], the passable cells next to
// `front` in neither `seen` nor (when given) `also_not`.
void ExpandLayer(const uint64_t* front, uint64_t* next, int a, int b, int rows,
                 const uint64_t* passable, const uint64_t* seen, const uint64_t* also_not) {
  for (int r = a; r <= b; ++r) {
    uint64_t reach = front[r] << 1 | front[r] >> 1;
    if (r > 0) reach |= front[r - 1];
    if (r + 1 < rows) reach |= front[r + 1];
    uint64_t n = reach & passable[r] & ~seen[r];
    if (also_not != nullptr) n &= ~also_not[r];
    next[r] = n;
  }
}

}  // namespace

Pos GridBfs::SourceOf(int index) const {
  SERT_CHECK(dist_at(index) != kUnreached);
  int k = index;
  while (parent_move_[static_cast<size_t>(k)] != kSource) {
    k = Back(k, parent_move_[static_cast<size_t>(k)], cols_);
  }
  return {static_cast<int16_t>(k / cols_), static_cast<int16_t>(k % cols_)};
}

std::vector<Move> GridBfs::PathTo(int index) const {
  SERT_CHECK(dist_at(index) != kUnreached);
  std::vector<Move> path;
  path.reserve(static_cast<size_t>(dist_at(index)));
  int k = index;
  while (parent_move_[static_cast<size_t>(k)] != kSource) {
    const int m = parent_move_[static_cast<size_t>(k)];
    path.push_back(static_cast<Move>(m));
    k = Back(k, m, cols_);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

std::optional<Move> GridBfs::FirstMove(int index) const {
  SERT_CHECK(dist_at(index) != kUnreached);
  int k = index;
  int first = -1;
  while (parent_move_[static_cast<size_t>(k)] != kSource) {
    first = parent_move_[static_cast<size_t>(k)];
    k = Back(k, first, cols_);
  }
  if (first < 0) return std::nullopt;
  return static_cast<Move>(first);
}

void BitRowsBfs::Resize(int rows, int cols) {
  SERT_CHECK(cols >= 1 && cols <= kMaxCols && rows >= 1);
  rows_ = rows;
  cols_ = cols;
  if (static_cast<int>(passable_.size()) < rows) {
    for (auto* v : {&passable_, &seen_, &front_, &next_, &sources_, &rival_front_, &rival_next_})
      v->resize(static_cast<size_t>(rows));
  }
}

void BitRowsBfs::SetGridRows(int rows, int cols, const uint64_t* passable) {
  Resize(rows, cols);
  const uint64_t keep = cols == 64 ? ~uint64_t{0} : (uint64_t{1} << cols) - 1;
  for (int r = 0; r < rows; ++r) passable_[static_cast<size_t>(r)] = passable[r] & keep;
}

void BitRowsBfs::Run(std::span<const int> sources, std::span<const Seed> seeds, int* dist,
                     int stop_near) {
  std::fill_n(sources_.begin(), rows_, uint64_t{0});
  for (const int s : sources) sources_[static_cast<size_t>(s / cols_)] |= uint64_t{1} << (s % cols_);
  RunRows(sources_.data(), seeds, dist, stop_near);
}

void BitRowsBfs::RunRows(const uint64_t* sources, std::span<const Seed> seeds, int* dist,
                         int stop_near) {
  Search<false>(sources, seeds, dist, stop_near, {});
}

void BitRowsBfs::RunRowsIn(const uint64_t* sources, std::span<const Seed> seeds, int* dist,
                           const Window& window) {
  Search<true>(sources, seeds, dist, -1, window);
}

template <bool kInWindow>
void BitRowsBfs::Search(const uint64_t* sources, std::span<const Seed> seeds, int* dist,
                        int stop_near, const Window& window) {
  const int rows = rows_, cols = cols_;
  const uint64_t* passable = passable_.data();
  uint64_t* seen = seen_.data();
  uint64_t* front = front_.data();
  uint64_t* next = next_.data();
  const uint64_t keep = cols == 64 ? ~uint64_t{0} : (uint64_t{1} << cols) - 1;
  // In a window: its passable cells not reached yet, and the row range it writes.
  int unreached = 0;
  const int w0 = kInWindow ? std::max(0, window.row0) : 0;
  const int w1 = kInWindow ? std::min(rows - 1, window.row1) : rows - 1;
  const uint64_t wcols = kInWindow ? window.cols & keep : keep;
  if constexpr (kInWindow) {
    for (int r = w0; r <= w1; ++r) unreached += std::popcount(passable[r] & wcols);
    if (w0 <= w1) std::fill(dist + w0 * cols, dist + (w1 + 1) * cols, kUnreached);
  } else {
    std::fill_n(dist, rows * cols, kUnreached);
  }
  // Marks `bits` of row r reached at distance d.
  auto write = [&](int r, uint64_t bits, int d) {
    if constexpr (kInWindow) {
      if (r < w0 || r > w1) return;
      bits &= wcols;
      unreached -= std::popcount(bits & passable[r]);
    }
    for (; bits != 0; bits &= bits - 1) dist[r * cols + std::countr_zero(bits)] = d;
  };
  int lo = rows, hi = -1;  // the rows holding the frontier
  for (int r = 0; r < rows; ++r) {
    const uint64_t bits = sources[r] & keep;
    front[r] = bits;
    seen[r] = bits;
    if (bits == 0) continue;
    lo = std::min(lo, r);
    hi = r;
    write(r, bits, 0);
  }
  // The seeds of distance d join the frontier of layer d, where nothing nearer reached them.
  size_t seed = 0;
  auto inject = [&](int d) {
    for (; seed < seeds.size() && seeds[seed].dist <= d; ++seed) {
      const int c = seeds[seed].cell, r = c / cols;
      const uint64_t bit = uint64_t{1} << (c % cols);
      if ((seen[r] & bit) != 0 || (passable[r] & bit) == 0) continue;
      write(r, bit, d);
      front[r] |= bit;
      seen[r] |= bit;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
  };
  inject(0);
  for (int d = 1; lo <= hi || seed < seeds.size(); ++d) {
    if constexpr (kInWindow) {
      if (unreached == 0) return;
    }
    if (stop_near >= 0 && dist[stop_near] >= 0 && dist[stop_near] < d - 1) return;
    if (lo > hi) {  // nothing in flight: the next seed starts the next layer
      d = std::max(d, seeds[seed].dist);
      inject(d);
      continue;
    }
    const int a = std::max(0, lo - 1), b = std::min(rows - 1, hi + 1);
    ExpandLayer(front, next, a, b, rows, passable, seen, nullptr);
    lo = rows;
    hi = -1;
    for (int r = a; r <= b; ++r) {
      front[r] = next[r];
      if (next[r] == 0) continue;
      seen[r] |= next[r];
      lo = std::min(lo, r);
      hi = r;
      write(r, next[r], d);
    }
    inject(d);
  }
}

void BitRowsBfs::Contest(const uint64_t* own_sources, const uint64_t* rival_sources,
                         const Window& window, int* own_dist, int* rival_dist, uint64_t* owned,
                         uint64_t* rival_seen) {
  const int rows = rows_, cols = cols_;
  const uint64_t* passable = passable_.data();
  uint64_t* front = front_.data();
  uint64_t* next = next_.data();
  uint64_t* rfront = rival_front_.data();
  uint64_t* rnext = rival_next_.data();
  const uint64_t keep = cols == 64 ? ~uint64_t{0} : (uint64_t{1} << cols) - 1;
  const int w0 = std::max(0, window.row0), w1 = std::min(rows - 1, window.row1);
  const uint64_t wcols = window.cols & keep;
  if (w0 <= w1) {
    std::fill(own_dist + w0 * cols, own_dist + (w1 + 1) * cols, kUnreached);
    std::fill(rival_dist + w0 * cols, rival_dist + (w1 + 1) * cols, kUnreached);
  }
  auto write = [&](int* dist, int r, uint64_t bits, int d) {
    if (r < w0 || r > w1) return;
    for (bits &= wcols; bits != 0; bits &= bits - 1) dist[r * cols + std::countr_zero(bits)] = d;
  };
  int lo = rows, hi = -1, rlo = rows, rhi = -1;  // the rows holding each frontier
  for (int r = 0; r < rows; ++r) {
    front[r] = owned[r] = own_sources[r] & keep;
    rfront[r] = rival_seen[r] = rival_sources[r] & keep;
    if (front[r] != 0) {
      lo = std::min(lo, r);
      hi = r;
      write(own_dist, r, front[r], 0);
    }
    if (rfront[r] != 0) {
      rlo = std::min(rlo, r);
      rhi = r;
      write(rival_dist, r, rfront[r], 0);
    }
  }
  // Commits layer d of a search: returns its new row range in [lo, hi].
  auto commit = [&](uint64_t* f, const uint64_t* n, uint64_t* seen, int* dist, int a, int b,
                    int d, int& new_lo, int& new_hi) {
    new_lo = rows;
    new_hi = -1;
    for (int r = a; r <= b; ++r) {
      f[r] = n[r];
      if (n[r] == 0) continue;
      seen[r] |= n[r];
      new_lo = std::min(new_lo, r);
      new_hi = r;
      write(dist, r, n[r], d);
    }
  };
  for (int d = 1; lo <= hi || rlo <= rhi; ++d) {
    // The own layer d first, against the rivals' cells of layers up to d − 1.
    const int a = std::max(0, lo - 1), b = std::min(rows - 1, hi + 1);
    const int ra = std::max(0, rlo - 1), rb = std::min(rows - 1, rhi + 1);
    if (lo <= hi) ExpandLayer(front, next, a, b, rows, passable, owned, rival_seen);
    if (rlo <= rhi) ExpandLayer(rfront, rnext, ra, rb, rows, passable, rival_seen, nullptr);
    if (lo <= hi) commit(front, next, owned, own_dist, a, b, d, lo, hi);
    if (rlo <= rhi) commit(rfront, rnext, rival_seen, rival_dist, ra, rb, d, rlo, rhi);
  }
}

uint64_t EqualBits(const uint8_t* row, int n, uint8_t value) {
  uint64_t bits = 0;
  int k = 0;
#if defined(__SSE2__)
  const __m128i v = _mm_set1_epi8(static_cast<char>(value));
  for (; k + 16 <= n; k += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + k));
    bits |= static_cast<uint64_t>(static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(x, v))))
            << k;
  }
#endif
  for (; k < n; ++k) bits |= static_cast<uint64_t>(row[k] == value) << k;
  return bits;
}

std::vector<int> BfsDistances(const GridMap& map, std::span<const Pos> sources) {
  GridBfs bfs(map.rows(), map.cols());
  bfs.Run(sources, FreeCells(map));
  return bfs.distances();
}

std::optional<std::vector<Move>> ShortestPath(const GridMap& map, Pos from, Pos to) {
  GridBfs bfs(map.rows(), map.cols());
  bfs.Run(from, FreeCells(map));
  if (!bfs.reached(to)) return std::nullopt;
  return bfs.PathTo(map.Index(to));
}

Move MoveBetween(Pos p, Pos q) {
  for (Move m : kAllMoves) {
    if (Apply(p, m) == q) return m;
  }
  SERT_CHECK(false && "cells are not 4-neighbours");
  return Move::kUp;
}

}  // namespace sert::world
