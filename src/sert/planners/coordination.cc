// Shared move rules of the planners (see coordination.h).
#include "sert/planners/coordination.h"

namespace sert::planners {

using world::Env;
using world::GridMap;
using world::Move;
using world::Pos;

namespace {

constexpr auto kObstacle = static_cast<uint8_t>(world::Cell::kObstacle);

bool Legal(const Env& env, int uav, Pos target) {
  const uint8_t mask = env.LegalMask(uav);
  for (Move m : world::kAllMoves) {
    if (world::Apply(env.pos(uav), m) == target) return (mask & (1u << static_cast<int>(m))) != 0;
  }
  return false;
}

// A later UAV j that `uav` hears sits in a dead end whose exit is `cell`.
bool ForcedForLater(const Env& env, int uav, Pos cell, const uint8_t* known) {
  for (int j = uav + 1; j < env.num_uavs(); ++j) {
    if (!env.alive(j) || !env.Hears(uav, j) || env.PendingTarget(j).Valid()) continue;
    const Pos pj = env.KnownPos(uav, j);
    if (pj.Valid() && DeadEndExit(env.truth(), known, pj) == cell) return true;
  }
  return false;
}

}  // namespace

bool ConflictsWithEarlier(const Env& env, int uav, Pos target) {
  const Pos me = env.pos(uav);
  for (int j = 0; j < env.num_uavs(); ++j) {
    if (j == uav || !env.Hears(uav, j)) continue;
    const Pos t = env.PendingTarget(j);  // valid only once j has chosen
    if (!t.Valid()) continue;
    if (t == target) return true;
    if (t == me && env.KnownPos(uav, j) == target) return true;
  }
  return false;
}

Pos DeadEndExit(const GridMap& grid, const uint8_t* known, Pos p) {
  Pos exit = world::kNoPos;
  int exits = 0;
  for (Move m : world::kAllMoves) {
    const Pos q = world::Apply(p, m);
    if (!grid.InBounds(q) || known[grid.Index(q)] == kObstacle) continue;
    exit = q;
    ++exits;
  }
  return exits == 1 ? exit : world::kNoPos;
}

bool SafeMove(const Env& env, int uav, Pos target, const uint8_t* known) {
  return Legal(env, uav, target) && known[env.truth().Index(target)] != kObstacle &&
         !ConflictsWithEarlier(env, uav, target) && !ForcedForLater(env, uav, target, known);
}

bool BackOff(const Env& env, int uav, Rng& rng) {
  const world::UavStep& last = env.last_step(uav);
  return last.acted && last.blocked && rng.Bernoulli(0.5);
}

Move YieldMove(const Env& env, int uav, const uint8_t* known, Rng& rng) {
  const Pos me = env.pos(uav);
  Move candidates[world::kNumMoves];
  uint32_t n = 0;
  for (Move m : world::kAllMoves) {
    const Pos q = world::Apply(me, m);
    if (!env.truth().InBounds(q) || !SafeMove(env, uav, q, known)) continue;
    if (DeadEndExit(env.truth(), known, q).Valid()) continue;
    candidates[n++] = m;
  }
  if (n > 0) return candidates[rng.UniformInt(n)];
  return FallbackMove(env, uav, known, rng);
}

Move FallbackMove(const Env& env, int uav, const uint8_t* known, Rng& rng) {
  const uint8_t mask = env.LegalMask(uav);
  const Pos me = env.pos(uav);
  for (int tier = 0; tier < 4; ++tier) {
    Move candidates[world::kNumMoves];
    uint32_t n = 0;
    for (Move m : world::kAllMoves) {
      if ((mask & (1u << static_cast<int>(m))) == 0) continue;
      const Pos q = world::Apply(me, m);
      if (tier == 0 && !SafeMove(env, uav, q, known)) continue;
      if (tier == 1 && ConflictsWithEarlier(env, uav, q)) continue;
      if (tier <= 2 && known[env.truth().Index(q)] == kObstacle) continue;
      candidates[n++] = m;
    }
    if (n > 0) return candidates[rng.UniformInt(n)];
  }
  // Only a UAV on a 1x1 grid has no legal move; Env::Choose reports it.
  return Move::kUp;
}

}  // namespace sert::planners
