// What an observer sees of the other UAVs in a decision phase (DESIGN.md §3, paper §3.2.1:
// "the positions and target positions of other UAVs"): the one home of that rule. The live
// encoder (observation.cc), the replay snapshot (replay/transition_store.cc) and the UGV's
// shadow of a lost UAV (fault/fault_tolerant_policy.cc) read it here.
//   kHeard (SERT-DQN, QMIX, VDN: UAV i with its merged CDM): every other UAV where i believes
//     it is (Env::KnownPos), and the targets chosen earlier in the step (UAVs j < i) by the
//     UAVs i hears (Env::Hears).
//   kSensed (MADQN: UAV i on its own): the alive UAVs within sense_radius (Chebyshev) at
//     their true positions, and their earlier targets.
//   kUgvShadow (the UGV standing in for lost UAV i, paper §4.5.2): the alive UAVs where the
//     UGV believes they are (Env::UgvBelievedPos), and the earlier targets of the UAVs the
//     UGV hears.
#pragma once

#include <cstdint>

#include "sert/world/env.h"
#include "sert/world/observation.h"
#include "sert/world/types.h"

namespace sert::world {

enum class Observer : uint8_t { kHeard, kSensed, kUgvShadow };

inline Observer ObserverOf(ObsKind kind) {
  return kind == ObsKind::kLocal ? Observer::kHeard : Observer::kSensed;
}

// Where the view of UAV `uav` by `observer` shows UAV `j` (kNoPos: not seen, or j == uav).
Pos SeenPos(const Env& env, Observer observer, int uav, int j);
// The target UAV `j` chose earlier in this step as that view shows it (kNoPos: none, not
// seen, or j >= uav: not chosen earlier).
Pos SeenTarget(const Env& env, Observer observer, int uav, int j);

// Fills view.others and view.targets (in UAV order) from `scratch`; for the UAVs' own
// observers also view.target_from (where the UAV of each target is seen). The UGV's shadow
// leaves target_from null: its safe moves skip the swap check (observation.h SafeMoves).
void SeeOthers(const Env& env, Observer observer, int uav, LocalScratch& scratch, LocalView& view);

}  // namespace sert::world
