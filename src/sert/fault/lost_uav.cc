// The value arithmetic of SERT-DQN+ execution (see lost_uav.h; paper §4.5.1).
#include "sert/fault/lost_uav.h"

#include "sert/core/error.h"

namespace sert::fault {

using world::kNumMoves;
using world::Move;

namespace {
float MaxLegal(const QRow& q, uint8_t legal) {
  return q[static_cast<size_t>(GreedyMove(q, legal))];
}
}  // namespace

Move GreedyMove(const QRow& q, uint8_t legal) {
  SERT_CHECK(legal != 0);
  int best = -1;
  for (int a = 0; a < kNumMoves; ++a) {
    if ((legal >> a & 1) == 0) continue;
    if (best < 0 || q[static_cast<size_t>(a)] > q[static_cast<size_t>(best)]) best = a;
  }
  return static_cast<Move>(best);
}

QRow IntermediateValues(std::span<const QRow> q, std::span<const float> w,
                        std::span<const uint8_t> legal, std::span<const uint8_t> active, int i) {
  SERT_CHECK(q.size() == w.size() && q.size() == legal.size() && q.size() == active.size());
  const auto me = static_cast<size_t>(i);
  float others = 0;  // Σ_{j≠i} w_j max_a Q_j: the other UAVs on their greedy moves
  for (size_t j = 0; j < q.size(); ++j) {
    if (j == me || active[j] == 0) continue;
    others += w[j] * MaxLegal(q[j], legal[j]);
  }
  QRow out{};
  for (int a = 0; a < kNumMoves; ++a) {
    out[static_cast<size_t>(a)] = w[me] * q[me][static_cast<size_t>(a)] + others;
  }
  return out;
}

QRow LostUavValues(const QRow& q_own, const QRow& q_int_last, int n) {
  QRow mixed{};
  for (int a = 0; a < kNumMoves; ++a) {
    const auto k = static_cast<size_t>(a);
    mixed[k] = (static_cast<float>(n) * q_own[k] + q_int_last[k]) / 2.0f;
  }
  return mixed;
}

Move LostUavMove(const QRow& q_own, const QRow& q_int_last, int n, uint8_t legal) {
  return GreedyMove(LostUavValues(q_own, q_int_last, n), legal);
}

}  // namespace sert::fault
