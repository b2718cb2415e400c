// The value arithmetic of SERT-DQN+ execution (paper §4.5.1; DESIGN.md §5), on plain arrays
// so each rule is checked on hand-built values:
//   q_int_i(a) = w_i Q_i(s_i, a) + Σ_{j≠i active} w_j max_{a' legal} Q_j(s_j, a')
// is the intermediate value of UAV i taking a while the others take their greedy moves
// (Q_int(S, A) = Σ_j w_j(S) Q_j(s_j, a_j), the SERT mixer), which the UGV sends each step to
// every UAV it hears; a lost UAV acts on
//   argmax_{a legal} (N · Q_i(s_i, a) + q_int_last_i(a)) / 2
// with the last q_int it received and the fleet size N of the networks it flies with.
// Ties go to the lowest move index (up, down, left, right).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "sert/world/types.h"

namespace sert::fault {

using QRow = std::array<float, world::kNumMoves>;

// argmax over the legal moves (bit m of `legal` = Move m); `legal` must not be 0.
world::Move GreedyMove(const QRow& q, uint8_t legal);

// q_int of UAV `i`: q[j], w[j], legal[j] per UAV slot; slots with active[j] == 0 (failed,
// returned) contribute nothing.
QRow IntermediateValues(std::span<const QRow> q, std::span<const float> w,
                        std::span<const uint8_t> legal, std::span<const uint8_t> active, int i);

// The lost UAV's values (n · q_own(a) + q_int_last(a)) / 2.
QRow LostUavValues(const QRow& q_own, const QRow& q_int_last, int n);

// The lost UAV's move: argmax_a (n · q_own(a) + q_int_last(a)) / 2 over the legal moves.
world::Move LostUavMove(const QRow& q_own, const QRow& q_int_last, int n, uint8_t legal);

}  // namespace sert::fault
