// The reward table of paper §3.2.3 (see rewards.h).
#include "sert/world/rewards.h"

namespace sert::world {

double AssignRewards(const RewardConfig& r, bool last, std::vector<UavStep>& steps) {
  double joint = 0;
  for (UavStep& s : steps) {
    if (!s.acted) continue;
    double v = r.step;
    if (s.blocked) {
      v = (last ? r.collision_last : r.collision) + r.step;
    } else if (s.new_cell) {
      v += last ? r.new_cell_last : r.new_cell;
    } else if (s.overlap) {
      v += last ? r.overlap_last : r.overlap;
    }
    s.reward = static_cast<float>(v);
    joint += v;
  }
  return joint;
}

}  // namespace sert::world
