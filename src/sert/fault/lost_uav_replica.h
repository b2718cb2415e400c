// The UGV's replica of a lost UAV (DESIGN.md §5; paper §4.5.2, the UGV's shadow): what the UGV
// can know of a UAV it no longer hears, so that its shadow runs the UAV's own network on the
// UAV's own view instead of the UGV's.
//   - While the UGV hears UAV i it keeps, at each step's start, the map and the other UAVs'
//     positions it last broadcast to i (which are i's map and i's knowledge of the others:
//     a UAV in contact holds the merged map), and the cell i chose to enter that step.
//   - When i is lost the replica starts in that cell (i flew its last heard move) with the
//     map plus that cell covered, the others where i last heard them, and no targets heard.
//     Each lost step the shadow decides i's move on the replica's view (View), the replica
//     steps there (Decide), and covers each cell it enters. So the shadow's view equals i's
//     own until i meets what the UGV cannot know: an obstacle nobody reported, a collision.
//     Its idle steps (Env::idle_steps) start from those i had when last heard and count on
//     as i's would: a step into a cell the replica's map shows covered, or a hover, adds one.
// The positions the UGV predicts are those of the replica: where i is after the current
// step (next()), so that the exchange broadcasts where i will be when the others decide.
// Parameters: none. Holds per UAV one map of rows × cols cells; a step allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sert/world/env.h"
#include "sert/world/observation.h"

namespace sert::fault {

class LostUavReplica {
 public:
  void Reset(int uavs, int rows, int cols);

  // At the start of a step where the UGV hears UAV `uav`: the map and positions it holds.
  void Heard(const world::Env& env, int uav);
  // The cell UAV `uav` chose to enter in that step (the UGV hears the target it uploads).
  void HeardTarget(int uav, world::Pos target) { at(uav).target = target; }

  // At the start of a step where UAV `uav` is lost: steps the replica to where the UAV is now
  // (its last heard target on the first lost step, then the cell Decide chose) and covers it.
  // Returns whether this is the loss window's first step.
  bool Advance(const world::Env& env, int uav);
  // UAV `uav`'s view as the UGV reconstructs it (valid until the next call for this UAV).
  world::LocalView View(const world::Env& env, int uav);
  // The moves the replica's map allows (Env::LegalMask on it).
  uint8_t Legal(const world::Env& env, int uav) const;
  // The shadow's move this step: the cell the replica will be in after it (a known obstacle
  // blocks: it hovers).
  void Decide(int uav, world::Move move);

  world::Pos pos(int uav) const { return at(uav).pos; }
  world::Pos next(int uav) const { return at(uav).next; }
  bool lost(int uav) const { return at(uav).lost; }
  int idle_steps(int uav) const { return at(uav).idle; }

 private:
  struct Uav {
    std::vector<uint8_t> cdm;  // rows * cols Cell values
    std::array<world::Pos, world::kMaxUavs> others{};
    int num_others = 0;
    world::Pos target = world::kNoPos;  // the last heard target
    world::Pos pos = world::kNoPos;     // where the replica is this step
    world::Pos next = world::kNoPos;    // where Decide sent it
    bool lost = false;
    int idle = 0;  // the UAV's idle steps as the replica counts them
  };
  Uav& at(int uav) { return uavs_[static_cast<size_t>(uav)]; }
  const Uav& at(int uav) const { return uavs_[static_cast<size_t>(uav)]; }
  // Covers `p` and counts the step into it in the idle steps (`moved`: the UAV entered it).
  void Cover(Uav& u, world::Pos p, bool moved);

  int rows_ = 0, cols_ = 0;
  std::vector<Uav> uavs_;
};

}  // namespace sert::fault
