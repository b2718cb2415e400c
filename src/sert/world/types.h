// Vocabulary of the coverage world (DESIGN.md §2): moves, cell values of the CDM (paper
// §3.1.1) and grid positions. Row 0 is the top row, `up` is row - 1, `left` is column - 1.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace sert::world {

// The four actions of paper §3.2.2; there is no "stay".
enum class Move : uint8_t { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };
inline constexpr int kNumMoves = 4;
inline constexpr std::array<Move, kNumMoves> kAllMoves = {Move::kUp, Move::kDown, Move::kLeft,
                                                          Move::kRight};

// Cell values of a CDM. Merging two CDMs is the element-wise max.
enum class Cell : uint8_t { kUncovered = 0, kCovered = 1, kObstacle = 2 };

struct Pos {
  int16_t row = -1;
  int16_t col = -1;
  friend bool operator==(Pos a, Pos b) = default;
  bool Valid() const { return row >= 0; }
};

inline constexpr Pos kNoPos{};

// The largest fleet (sizes the views' fixed arrays, so that they allocate nothing). A shared
// network's UAV one-hot has fewer slots (agents/primary_networks.h), the exact search fewer
// UAVs (planners/exact_search.h).
inline constexpr int kMaxUavs = 64;

inline Pos Apply(Pos p, Move m) {
  switch (m) {
    case Move::kUp:
      return {static_cast<int16_t>(p.row - 1), p.col};
    case Move::kDown:
      return {static_cast<int16_t>(p.row + 1), p.col};
    case Move::kLeft:
      return {p.row, static_cast<int16_t>(p.col - 1)};
    case Move::kRight:
      return {p.row, static_cast<int16_t>(p.col + 1)};
  }
  return p;
}

inline std::string_view MoveName(Move m) {
  constexpr std::array<std::string_view, kNumMoves> kNames = {"up", "down", "left", "right"};
  return kNames[static_cast<int>(m)];
}

inline std::optional<Move> ParseMove(std::string_view s) {
  for (Move m : kAllMoves) {
    if (MoveName(m) == s) return m;
  }
  return std::nullopt;
}

}  // namespace sert::world
