// The grid map of a target area (DESIGN.md §2): free and obstacle cells, optional start
// cells, the loaders for MovingAI `.map` files and the plain ASCII format, and seeded random
// obstacles. A map knows nothing of UAVs beyond its optional start cells.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sert/core/rng.h"
#include "sert/world/types.h"

namespace sert::world {

class GridMap {
 public:
  GridMap() = default;
  GridMap(int rows, int cols);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  int Index(Pos p) const { return p.row * cols_ + p.col; }
  Pos At(int index) const {
    return {static_cast<int16_t>(index / cols_), static_cast<int16_t>(index % cols_)};
  }
  bool InBounds(Pos p) const { return p.row >= 0 && p.col >= 0 && p.row < rows_ && p.col < cols_; }
  bool Blocked(Pos p) const { return blocked_[static_cast<size_t>(Index(p))] != 0; }
  bool BlockedAt(int index) const { return blocked_[static_cast<size_t>(index)] != 0; }
  void SetBlocked(Pos p, bool blocked) { blocked_[static_cast<size_t>(Index(p))] = blocked; }
  const std::vector<uint8_t>& blocked() const { return blocked_; }
  int CountFree() const;
  bool IsEdge(Pos p) const {
    return p.row == 0 || p.col == 0 || p.row == rows_ - 1 || p.col == cols_ - 1;
  }

  // Start cells marked in the file (`U` in the ASCII format), row-major order.
  const std::vector<Pos>& starts() const { return starts_; }
  void set_starts(std::vector<Pos> starts) { starts_ = std::move(starts); }

  // Places `count` obstacles on distinct free cells not in `keep_free`, drawn from `rng`.
  // Throws InputError when there are not enough free cells.
  void AddRandomObstacles(int count, const std::vector<Pos>& keep_free, Rng& rng);

  // `#`/`.` rows (with `U` for starts), for printing.
  std::string ToAscii() const;

 private:
  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint8_t> blocked_;
  std::vector<Pos> starts_;
};

// Loads a map; the format is chosen by content: a MovingAI file starts with "type".
// Errors name the file, line and column. `source` names the text in messages.
GridMap ParseMap(std::string_view text, std::string_view source);
GridMap LoadMap(const std::string& path);

}  // namespace sert::world
