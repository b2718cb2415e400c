// Writing one snapshot record (see transition_record.h).
#include "sert/replay/transition_record.h"

#include <algorithm>
#include <cstring>

#include "sert/world/others_view.h"

namespace sert::replay::record {

void Snapshot(const Env& env, int uav, ObsKind kind, int cells, Fields fields, uint8_t* rec) {
  const bool move_steps = fields.move_steps, sized = fields.sized;
  const int n = env.num_uavs();
  std::memcpy(rec, kind == ObsKind::kLocal ? env.cdm(uav) : env.self_cdm(uav),
              static_cast<size_t>(env.rows() * env.cols()));
  std::memset(rec + env.rows() * env.cols(), 0,
              static_cast<size_t>(cells - env.rows() * env.cols()));
  const world::Observer observer = world::ObserverOf(kind);
  uint8_t* positions = rec + PosOffset(cells);
  uint8_t* targets = rec + TargetOffset(cells, n);
  for (int j = 0; j < n; ++j) {
    PutPos(positions + 2 * j, j == uav ? env.pos(uav) : world::SeenPos(env, observer, uav, j));
    PutPos(targets + 2 * j, world::SeenTarget(env, observer, uav, j));
  }
  PutU16(rec + StepOffset(cells, n), static_cast<uint16_t>(env.step()));
  rec[ActionOffset(cells, n)] = static_cast<uint8_t>(env.LegalMask(uav) << 4);
  rec[FlagsOffset(cells, n)] =
      static_cast<uint8_t>((env.alive(uav) ? kAlive : 0) | (env.connected(uav) ? kConnected : 0));
  const float zero = 0;
  std::memcpy(rec + RewardOffset(cells, n), &zero, sizeof zero);
  if (move_steps) {
    rec[StepsOffset(cells, n)] = kNoSteps | kNoSteps << 4;
    rec[StepsOffset(cells, n) + 1] = kNoSteps | kNoSteps << 4;
  }
  if (sized) {
    rec[SizeOffset(cells, n, move_steps)] = static_cast<uint8_t>(env.rows());
    rec[SizeOffset(cells, n, move_steps) + 1] = static_cast<uint8_t>(env.cols());
  }
  if (fields.idle) {
    rec[IdleOffset(cells, n, move_steps, sized)] =
        static_cast<uint8_t>(std::min(env.idle_steps(uav), 255));
  }
}

}  // namespace sert::replay::record
