// The reward table (DESIGN.md §2 "Rewards"; paper §3.2.3, Table 1): per UAV that acted this
// step, `step` plus, for a blocked move, the collision reward, for a move into an uncovered
// cell the new-cell reward, and for a move into a covered cell the overlap reward; at the
// last step k = K_f each takes its `_last` value (a collision replaces, not adds to, the
// step's value: collision + step).
#pragma once

#include <vector>

#include "sert/world/scenario.h"
#include "sert/world/types.h"

namespace sert::world {

// What happened to one UAV in the last step.
struct UavStep {
  Move action = Move::kUp;
  bool acted = false;    // alive and chose a move
  bool blocked = false;  // hovered: collision with an obstacle or a UAV
  bool new_cell = false;
  bool overlap = false;
  float reward = 0;
};

// Writes each step's reward (float) and returns the joint reward in double, from the table's
// values. `last`: this step ended the episode.
double AssignRewards(const RewardConfig& rewards, bool last, std::vector<UavStep>& steps);

}  // namespace sert::world
