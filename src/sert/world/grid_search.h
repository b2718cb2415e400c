// Breadth-first search on the 4-connected grid (DESIGN.md §2: moves up, down, left, right),
// the one grid search of the project: the environment (cells to cover, the return leg to the
// edge), the planners and the lower bound, and the fault layer's way back to the UGV share
// it. Distances from one or several sources over the cells a predicate lets through, and
// shortest paths read back from the search tree.
//
// Ties are broken deterministically: sources are expanded in the order given and neighbours
// in Move order (up, down, left, right), so the first cell to reach another is always the
// same and so is every extracted path.
//
// A GridBfs keeps its buffers between runs; a planner that searches every step allocates
// nothing after the first search.
//
// BitRowsBfs is the same search specialised for one use: distances only (no search tree, no
// paths) on grids of at most 64 columns, for the window observation's four searches per
// encoding (world/observation.h), where it is faster than the queue (bench/world_bench,
// EncodeLocalWindow).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "sert/core/error.h"
#include "sert/world/grid_map.h"
#include "sert/world/types.h"

namespace sert::world {

inline constexpr int kUnreached = -1;

class GridBfs {
 public:
  GridBfs() = default;
  GridBfs(int rows, int cols) { Resize(rows, cols); }

  void Resize(int rows, int cols);
  int rows() const { return rows_; }
  int cols() const { return cols_; }

  // Searches from `sources` (distance 0 each, duplicates ignored). `passable(from, to)` says
  // whether the step between the neighbouring cell indices `from` -> `to` may be taken; it is
  // asked once per edge at most.
  template <class Passable>
  void Run(std::span<const Pos> sources, Passable&& passable) {
    Run(sources, passable, [](int) { return true; });
  }
  template <class Passable>
  void Run(Pos source, Passable&& passable) {
    Run(std::span<const Pos>(&source, 1), passable);
  }
  // As Run, calling `expand(index)` as each cell is taken from the queue (in order of
  // distance); the search stops when it returns false. Cells not yet expanded by then may
  // have their distances set (they were queued) or not.
  template <class Passable, class Expand>
  void Run(std::span<const Pos> sources, Passable&& passable, Expand&& expand) {
    Search(sources, passable, expand);
  }
  template <class Passable, class Expand>
  void Run(Pos source, Passable&& passable, Expand&& expand) {
    Run(std::span<const Pos>(&source, 1), passable, expand);
  }
  // As Run, from cell indices (row * cols + col).
  template <class Passable>
  void RunFromCells(std::span<const int> sources, Passable&& passable) {
    Search(sources, passable, [](int) { return true; });
  }

  int dist(Pos p) const { return dist_[static_cast<size_t>(Index(p))]; }
  int dist_at(int index) const { return dist_[static_cast<size_t>(index)]; }
  bool reached(Pos p) const { return dist(p) != kUnreached; }
  const std::vector<int>& distances() const { return dist_; }
  // Cell indices in the order they were reached (sources first): non-decreasing distance.
  std::span<const int> order() const { return {queue_.data(), static_cast<size_t>(reached_)}; }
  int num_reached() const { return reached_; }
  // Largest distance of a reached cell (0 when only sources were reached).
  int max_dist() const {
    return reached_ > 0 ? dist_at(queue_[static_cast<size_t>(reached_ - 1)]) : 0;
  }

  // The source whose search tree reaches `index`, and the moves from it to `index`.
  // Requires that `index` was reached.
  Pos SourceOf(int index) const;
  std::vector<Move> PathTo(int index) const;
  // The first move on the tree path from its source to `index` (nullopt for a source).
  std::optional<Move> FirstMove(int index) const;

 private:
  int Index(Pos p) const { return p.row * cols_ + p.col; }
  int Index(int index) const { return index; }
  template <class Source, class Passable, class Expand>
  void Search(std::span<const Source> sources, Passable&& passable, Expand&& expand);

  int rows_ = 0;
  int cols_ = 0;
  int reached_ = 0;
  std::vector<int> dist_;
  std::vector<int> queue_;
  static constexpr uint8_t kSource = 0xff;
  std::vector<uint8_t> parent_move_;  // Move that entered the cell; kSource for a source
};

// Multi-source distances on a grid of at most kMaxCols columns, bit-parallel: row r is one
// 64-bit word (bit k = column k), and one BFS layer is the frontier shifted four ways, masked
// by the passable cells not reached yet, over the rows next to the frontier only. A BFS layer
// is unique, so every distance equals GridBfs::Run's from the same sources over the same
// passable cells. Buffers are kept between runs.
class BitRowsBfs {
 public:
  static constexpr int kMaxCols = 64;

  // The grid of the next runs: rows x cols cells (cols <= kMaxCols), `passable(index)`
  // whether a step into the cell may be taken.
  template <class Passable>
  void SetGrid(int rows, int cols, Passable&& passable);
  int rows() const { return rows_; }
  int cols() const { return cols_; }

  // dist[c] for every cell c (rows * cols entries): the steps from the nearest of `sources`
  // (cell indices; distance 0 each), kUnreached where none reaches. With `stop_near` >= 0
  // the search stops one layer after that cell is reached, which leaves exact distances at
  // it and its four neighbours (a neighbour is at most one layer further) and may leave
  // kUnreached beyond.
  void Run(std::span<const int> sources, int* dist, int stop_near = -1) {
    Run(sources, {}, dist, stop_near);
  }
  // A source entering the search at a distance of its own.
  struct Seed {
    int cell = 0;
    int dist = 0;
  };
  // As Run, with `seeds` too (sorted by dist, each >= 0): the distances are those from a
  // virtual cell at distance 0 that reaches each seed's cell in seed.dist steps.
  void Run(std::span<const int> sources, std::span<const Seed> seeds, int* dist,
           int stop_near = -1);

  // The same from words: row r's passable cells (SetGridRows) or sources (RunRows) are the
  // set bits of word r, one per row (bits at or past cols are ignored).
  void SetGridRows(int rows, int cols, const uint64_t* passable);
  void RunRows(const uint64_t* sources, std::span<const Seed> seeds, int* dist,
               int stop_near = -1);
  // A rectangle of cells whose distances alone are wanted: rows [row0, row1], the columns of
  // the bits of `cols`.
  struct Window {
    int row0 = 0;
    int row1 = -1;
    uint64_t cols = 0;
  };
  // As RunRows, writing dist only inside `window` (elsewhere dist is left as it was) and
  // stopping once every passable cell of it is reached.
  void RunRowsIn(const uint64_t* sources, std::span<const Seed> seeds, int* dist,
                 const Window& window);

  // Two searches at once: the rivals' from `rival_sources` over every passable cell, and the
  // own from `own_sources` over the cells no rival reaches in fewer steps (a tie goes to own).
  // A shortest path to a cell at least as near the own sources as the rivals passes only such
  // cells, so the own search reaches exactly those cells (and any no rival reaches), at their
  // true distances. After it, owned[r] holds the cells the own search reached and
  // rival_seen[r] those the rivals did; own_dist and rival_dist their distances inside
  // `window` (kUnreached there where not reached; left as they were outside).
  void Contest(const uint64_t* own_sources, const uint64_t* rival_sources, const Window& window,
               int* own_dist, int* rival_dist, uint64_t* owned, uint64_t* rival_seen);

 private:
  void Resize(int rows, int cols);
  template <bool kInWindow>
  void Search(const uint64_t* sources, std::span<const Seed> seeds, int* dist, int stop_near,
              const Window& window);

  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint64_t> passable_, seen_, front_, next_, sources_;  // one word per row
  std::vector<uint64_t> rival_front_, rival_next_;                   // Contest's rivals
};

// Bit k set where row[k] == value, for k < n <= 64.
uint64_t EqualBits(const uint8_t* row, int n, uint8_t value);

// Predicate for searches on a map: a step into any free cell.
inline auto FreeCells(const GridMap& map) {
  return [&map](int /*from*/, int to) { return !map.BlockedAt(to); };
}

// Distances over the free cells of `map` from `sources` (kUnreached elsewhere).
std::vector<int> BfsDistances(const GridMap& map, std::span<const Pos> sources);

// A shortest path over free cells from `from` to `to` (empty when equal), or nullopt when
// `to` cannot be reached.
std::optional<std::vector<Move>> ShortestPath(const GridMap& map, Pos from, Pos to);

// The move from `p` to its 4-neighbour `q`.
Move MoveBetween(Pos p, Pos q);

// ---------------------------------------------------------------------------- template

template <class Source, class Passable, class Expand>
void GridBfs::Search(std::span<const Source> sources, Passable&& passable, Expand&& expand) {
  // The buffers and sizes in locals: the stores into parent_move_ (bytes) could alias the
  // members, which would reload them at every step.
  int* const dist = dist_.data();
  int* const queue = queue_.data();
  uint8_t* const parent = parent_move_.data();
  const int rows = rows_;
  const int cols = cols_;
  std::fill(dist_.begin(), dist_.end(), kUnreached);
  int head = 0;
  int tail = 0;
  for (const Source s : sources) {
    const int k = Index(s);
    if (dist[k] != kUnreached) continue;
    dist[k] = 0;
    parent[k] = kSource;
    queue[tail++] = k;
  }
  while (head < tail) {
    const int k = queue[head++];
    if (!expand(k)) break;
    const int row = k / cols;
    const int col = k % cols;
    const int next = dist[k] + 1;
    // Neighbours in Move order: up, down, left, right.
    const int nbr[kNumMoves] = {row > 0 ? k - cols : -1, row + 1 < rows ? k + cols : -1,
                                col > 0 ? k - 1 : -1, col + 1 < cols ? k + 1 : -1};
    for (int m = 0; m < kNumMoves; ++m) {
      const int q = nbr[m];
      if (q < 0 || dist[q] != kUnreached) continue;
      if (!passable(k, q)) continue;
      dist[q] = next;
      parent[q] = static_cast<uint8_t>(m);
      queue[tail++] = q;
    }
  }
  reached_ = tail;
}

template <class Passable>
void BitRowsBfs::SetGrid(int rows, int cols, Passable&& passable) {
  Resize(rows, cols);
  for (int r = 0; r < rows; ++r) {
    uint64_t bits = 0;
    for (int k = 0; k < cols; ++k) bits |= static_cast<uint64_t>(passable(r * cols + k)) << k;
    passable_[static_cast<size_t>(r)] = bits;
  }
}

}  // namespace sert::world
