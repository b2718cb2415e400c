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
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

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
  void Run(std::span<const Pos> sources, Passable&& passable, Expand&& expand);
  template <class Passable, class Expand>
  void Run(Pos source, Passable&& passable, Expand&& expand) {
    Run(std::span<const Pos>(&source, 1), passable, expand);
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

  int rows_ = 0;
  int cols_ = 0;
  int reached_ = 0;
  std::vector<int> dist_;
  std::vector<int> queue_;
  static constexpr uint8_t kSource = 0xff;
  std::vector<uint8_t> parent_move_;  // Move that entered the cell; kSource for a source
};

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

template <class Passable, class Expand>
void GridBfs::Run(std::span<const Pos> sources, Passable&& passable, Expand&& expand) {
  std::fill(dist_.begin(), dist_.end(), kUnreached);
  int head = 0;
  int tail = 0;
  for (const Pos s : sources) {
    const int k = Index(s);
    if (dist_[static_cast<size_t>(k)] != kUnreached) continue;
    dist_[static_cast<size_t>(k)] = 0;
    parent_move_[static_cast<size_t>(k)] = kSource;
    queue_[static_cast<size_t>(tail++)] = k;
  }
  while (head < tail) {
    const int k = queue_[static_cast<size_t>(head++)];
    if (!expand(k)) break;
    const int row = k / cols_;
    const int col = k % cols_;
    const int next = dist_[static_cast<size_t>(k)] + 1;
    // Neighbours in Move order: up, down, left, right.
    const int nbr[kNumMoves] = {row > 0 ? k - cols_ : -1, row + 1 < rows_ ? k + cols_ : -1,
                                col > 0 ? k - 1 : -1, col + 1 < cols_ ? k + 1 : -1};
    for (int m = 0; m < kNumMoves; ++m) {
      const int q = nbr[m];
      if (q < 0 || dist_[static_cast<size_t>(q)] != kUnreached) continue;
      if (!passable(k, q)) continue;
      dist_[static_cast<size_t>(q)] = next;
      parent_move_[static_cast<size_t>(q)] = static_cast<uint8_t>(m);
      queue_[static_cast<size_t>(tail++)] = q;
    }
  }
  reached_ = tail;
}

}  // namespace sert::world
