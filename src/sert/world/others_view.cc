// What an observer sees of the other UAVs (see others_view.h; paper §3.2.1, §4.5.2).
#include "sert/world/others_view.h"

#include <cstdlib>

namespace sert::world {

namespace {
bool WithinRadius(Pos a, Pos b, int r) {
  return std::abs(a.row - b.row) <= r && std::abs(a.col - b.col) <= r;
}

bool Sensed(const Env& env, int uav, int j) {
  return env.alive(j) &&
         WithinRadius(env.pos(j), env.pos(uav), env.world().config().fleet.sense_radius);
}
}  // namespace

Pos SeenPos(const Env& env, Observer observer, int uav, int j) {
  if (j == uav) return kNoPos;
  switch (observer) {
    case Observer::kHeard:
      return env.KnownPos(uav, j);
    case Observer::kSensed:
      return Sensed(env, uav, j) ? env.pos(j) : kNoPos;
    case Observer::kUgvShadow:
      return env.alive(j) ? env.UgvBelievedPos(j) : kNoPos;
  }
  return kNoPos;
}

Pos SeenTarget(const Env& env, Observer observer, int uav, int j) {
  if (j >= uav) return kNoPos;
  const Pos t = env.PendingTarget(j);
  if (!t.Valid()) return kNoPos;
  bool seen = false;
  switch (observer) {
    case Observer::kHeard:
      seen = env.Hears(uav, j);
      break;
    case Observer::kSensed:
      seen = Sensed(env, uav, j);
      break;
    case Observer::kUgvShadow:
      seen = env.UgvHears(j);
      break;
  }
  return seen ? t : kNoPos;
}

void SeeOthers(const Env& env, Observer observer, int uav, LocalScratch& scratch, LocalView& v) {
  const int n = env.num_uavs();
  for (int j = 0; j < n; ++j) {
    const Pos p = SeenPos(env, observer, uav, j);
    if (p.Valid()) scratch.others[v.num_others++] = p;
  }
  for (int j = 0; j < uav; ++j) {
    const Pos t = SeenTarget(env, observer, uav, j);
    if (!t.Valid()) continue;
    scratch.target_from[v.num_targets] = SeenPos(env, observer, uav, j);
    scratch.targets[v.num_targets++] = t;
  }
  v.others = scratch.others;
  v.targets = scratch.targets;
  v.target_from = observer == Observer::kUgvShadow ? nullptr : scratch.target_from;
}

}  // namespace sert::world
