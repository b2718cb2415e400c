// The UGV's replica of a lost UAV (see lost_uav_replica.h).
#include "sert/fault/lost_uav_replica.h"

#include <algorithm>

#include "sert/world/moves_and_collisions.h"
#include "sert/world/others_view.h"

namespace sert::fault {

using world::Cell;
using world::Pos;

namespace {
constexpr auto kObstacle = static_cast<uint8_t>(Cell::kObstacle);
constexpr auto kCovered = static_cast<uint8_t>(Cell::kCovered);
constexpr auto kUncovered = static_cast<uint8_t>(Cell::kUncovered);
}  // namespace

void LostUavReplica::Reset(int uavs, int rows, int cols) {
  rows_ = rows;
  cols_ = cols;
  uavs_.resize(static_cast<size_t>(uavs));
  for (Uav& u : uavs_) {
    u.cdm.assign(static_cast<size_t>(rows * cols), 0);
    u.num_others = 0;
    u.target = u.pos = u.next = world::kNoPos;
    u.lost = false;
    u.idle = 0;
  }
}

void LostUavReplica::Heard(const world::Env& env, int uav) {
  Uav& u = at(uav);
  const uint8_t* map = env.ugv_broadcast_cdm();
  std::copy(map, map + static_cast<size_t>(rows_) * static_cast<size_t>(cols_), u.cdm.begin());
  // What the UAV knows of the others is what the UGV broadcast to it (SeenPos of kHeard).
  u.num_others = 0;
  for (int j = 0; j < env.num_uavs(); ++j) {
    const Pos p = world::SeenPos(env, world::Observer::kHeard, uav, j);
    if (p.Valid()) u.others[static_cast<size_t>(u.num_others++)] = p;
  }
  u.target = world::kNoPos;
  u.pos = u.next = env.pos(uav);
  u.lost = false;
  u.idle = env.idle_steps(uav);
}

void LostUavReplica::Cover(Uav& u, Pos p, bool moved) {
  uint8_t& cell = u.cdm[static_cast<size_t>(p.row * cols_ + p.col)];
  u.idle = moved && cell == kUncovered ? 0 : u.idle + 1;
  if (cell != kObstacle) cell = kCovered;
}

bool LostUavReplica::Advance(const world::Env& env, int uav) {
  Uav& u = at(uav);
  const bool first = !u.lost;
  if (first) {
    u.lost = true;
    // The last heard move, unless into an obstacle the UGV knows (the UAV hovered).
    const Pos t = u.target;
    const bool moved = t.Valid() && env.ugv_broadcast_cdm()[t.row * cols_ + t.col] != kObstacle;
    const Pos from = u.pos;
    u.pos = moved ? t : env.UgvBelievedPos(uav);
    if (u.pos.Valid()) Cover(u, u.pos, moved && u.pos != from);
  } else {
    const Pos from = u.pos;
    u.pos = u.next;
    if (u.pos.Valid()) Cover(u, u.pos, u.pos != from);
  }
  u.next = u.pos;
  return first;
}

world::LocalView LostUavReplica::View(const world::Env& env, int uav) {
  const Uav& u = at(uav);
  world::LocalView v;
  v.rows = rows_;
  v.cols = cols_;
  v.cdm = u.cdm.data();
  v.self = u.pos;
  v.others = u.others.data();
  v.num_others = u.num_others;
  v.endurance_left = env.endurance_left();
  v.connected = false;
  v.idle_steps = u.idle;
  return v;
}

uint8_t LostUavReplica::Legal(const world::Env& env, int uav) const {
  const Uav& u = at(uav);
  return world::LegalMoves(rows_, cols_, u.pos, u.cdm.data(),
                           env.world().config().rules.mask_known_obstacles);
}

void LostUavReplica::Decide(int uav, world::Move move) {
  Uav& u = at(uav);
  const Pos to = world::Apply(u.pos, move);
  u.next = u.cdm[static_cast<size_t>(to.row * cols_ + to.col)] == kObstacle ? u.pos : to;
}

}  // namespace sert::fault
