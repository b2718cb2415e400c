// The compact ring buffer of transition_store.h (DESIGN.md §4, "Storage"). One record per
// (group, UAV slot), little-endian, `cells + 4 * uavs + 8` bytes:
//   [cells]     CDM bytes (merged env.cdm(i) for kLocal, env.self_cdm(i) for kLocalOnly)
//   [2 * uavs]  positions (row, col): slot i is the UAV's own true position, slot j what
//               UAV i's observation shows of UAV j; 255 = none
//   [2 * uavs]  targets chosen earlier in the step that UAV i sees (slots j < i); 255 = none
//   [2]         step of the group (uint16), giving endurance_left = 1 - step / max_steps
//   [1]         action (low nibble) | env.LegalMask(i) at snapshot time (high nibble)
//   [1]         SnapshotFlags
//   [4]         reward (float)
// The snapshot stores what world/others_view.h says the UAV sees of the others, as
// world::MakeLocalView does, and the encoders rebuild a world::LocalView / GlobalView from the
// bytes, so encodings equal the live ones exactly.
#include "sert/replay/transition_store.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "sert/core/error.h"
#include "sert/world/others_view.h"

namespace sert::replay {

namespace {

constexpr int kMaxSide = 255;  // positions are bytes; 255 means "none"
constexpr uint8_t kNoByte = 255;
constexpr int kMaxCells = kMaxSide * kMaxSide;
constexpr int kMaxRejections = 1024;  // then an exact scan (keeps draws uniform)
constexpr char kMagic[8] = {'S', 'E', 'R', 'T', 'R', 'P', 'L', '1'};
constexpr uint32_t kFormatVersion = 2;  // 2: the demonstration prefix

// Field offsets inside one record.
int PosOffset(int cells) { return cells; }
int TargetOffset(int cells, int uavs) { return cells + 2 * uavs; }
int StepOffset(int cells, int uavs) { return cells + 4 * uavs; }
// The action byte: the move flown (bits 0-1), an expert label's offset from it (bits 2-3),
// the legal-move mask (bits 4-7).
static_assert(world::kNumMoves == 4, "the action byte holds a move in 2 bits");
int ActionOffset(int cells, int uavs) { return cells + 4 * uavs + 2; }
int FlagsOffset(int cells, int uavs) { return cells + 4 * uavs + 3; }
int RewardOffset(int cells, int uavs) { return cells + 4 * uavs + 4; }
// Move steps (stores made with move_steps): one nibble per move, 15 = unknown.
int StepsOffset(int cells, int uavs) { return cells + 4 * uavs + 8; }
constexpr uint8_t kNoSteps = 15;

void PutPos(uint8_t* at, Pos p) {
  at[0] = p.Valid() ? static_cast<uint8_t>(p.row) : kNoByte;
  at[1] = p.Valid() ? static_cast<uint8_t>(p.col) : kNoByte;
}

Pos GetPos(const uint8_t* at) {
  if (at[0] == kNoByte) return world::kNoPos;
  return {static_cast<int16_t>(at[0]), static_cast<int16_t>(at[1])};
}

void PutU16(uint8_t* at, uint16_t v) {
  at[0] = static_cast<uint8_t>(v & 0xff);
  at[1] = static_cast<uint8_t>(v >> 8);
}

uint16_t GetU16(const uint8_t* at) {
  return static_cast<uint16_t>(at[0] | (static_cast<unsigned>(at[1]) << 8));
}

// Little-endian serialisation into a buffer sized up front.
class Writer {
 public:
  explicit Writer(uint8_t* out) : out_(out) {}
  void Bytes(const void* p, size_t n) {
    std::memcpy(out_ + at_, p, n);
    at_ += n;
  }
  void U64(uint64_t v) {
    for (int k = 0; k < 8; ++k) out_[at_++] = static_cast<uint8_t>(v >> (8 * k));
  }
  size_t written() const { return at_; }

 private:
  uint8_t* out_;
  size_t at_ = 0;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, const std::string& source)
      : data_(data), size_(size), source_(source) {}
  const uint8_t* Bytes(size_t n) {
    Need(n);
    const uint8_t* p = data_ + at_;
    at_ += n;
    return p;
  }
  uint64_t U64() {
    const uint8_t* p = Bytes(8);
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(p[k]) << (8 * k);
    return v;
  }
  int64_t I64() { return static_cast<int64_t>(U64()); }
  size_t left() const { return size_ - at_; }

 private:
  void Need(size_t n) const {
    if (n > size_ - at_) {
      ThrowInput("{}: truncated replay buffer ({} bytes, needs at least {})", source_, size_,
                 at_ + n);
    }
  }
  const uint8_t* data_;
  size_t size_;
  const std::string& source_;
  size_t at_ = 0;
};

const char* KindName(ObsKind kind) { return kind == ObsKind::kLocal ? "local" : "local-only"; }

}  // namespace

// Offsets of one snapshot's fields, for a store's grid and fleet.
struct TransitionStore::Slot {
  int positions;
  int targets;
  int step;
  int action;
  int flags;
  int reward;
  static Slot Of(int cells, int uavs) {
    return {PosOffset(cells),          TargetOffset(cells, uavs), StepOffset(cells, uavs),
            ActionOffset(cells, uavs), FlagsOffset(cells, uavs),  RewardOffset(cells, uavs)};
  }
};

namespace {

// Snapshot of UAV `uav` of `env` into `rec` (action, reward and episode flags left empty;
// move steps, when the store keeps them, unknown).
void Snapshot(const Env& env, int uav, ObsKind kind, int cells, bool move_steps, uint8_t* rec) {
  const int n = env.num_uavs();
  std::memcpy(rec, kind == ObsKind::kLocal ? env.cdm(uav) : env.self_cdm(uav),
              static_cast<size_t>(cells));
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
}

}  // namespace

TransitionStore::TransitionStore(int rows, int cols, int uavs, int64_t capacity, ObsKind kind,
                                 world::ObsSpec frame, bool move_steps)
    : rows_(rows),
      cols_(cols),
      cells_(rows * cols),
      uavs_(uavs),
      kind_(kind),
      move_steps_(move_steps),
      frame_(frame) {
  if (rows < 1 || cols < 1 || rows > kMaxSide || cols > kMaxSide) {
    ThrowInput(
        "replay: a {}x{} grid does not fit the compact replay store (1 to {} cells per "
        "side)",
        rows, cols, kMaxSide);
  }
  if (uavs < 1 || uavs > world::kMaxUavs) {
    ThrowInput("replay: {} UAVs do not fit the compact replay store (1 to {})", uavs,
               world::kMaxUavs);
  }
  capacity_groups_ = capacity / uavs;
  if (capacity_groups_ < 2) {
    ThrowInput("replay.capacity = {} holds fewer than 2 steps of {} UAVs", capacity, uavs);
  }
  if (capacity_groups_ * uavs > std::numeric_limits<uint32_t>::max()) {
    ThrowInput("replay.capacity = {} exceeds {} UAV-transitions", capacity,
               std::numeric_limits<uint32_t>::max());
  }
  record_bytes_ = static_cast<int>(BytesPerTransition(rows, cols, uavs, move_steps));
  // Default-initialised on purpose: pages are touched only when first written.
  data_.reset(new uint8_t[static_cast<size_t>(capacity_groups_ * uavs_ * record_bytes_)]);
  staging_.assign(static_cast<size_t>(uavs_ * record_bytes_), 0);
  staged_.assign(static_cast<size_t>(uavs_), 0);
}

int64_t TransitionStore::BytesPerTransition(int rows, int cols, int uavs, bool move_steps) {
  return static_cast<int64_t>(rows) * cols + 4 * static_cast<int64_t>(uavs) + 8 +
         (move_steps ? 2 : 0);
}

uint8_t* TransitionStore::Record(int64_t group, int uav) {
  return data_.get() + (group * uavs_ + uav) * record_bytes_;
}

const uint8_t* TransitionStore::Record(int64_t group, int uav) const {
  return data_.get() + (group * uavs_ + uav) * record_bytes_;
}

// ---------------------------------------------------------------------------- writing

void TransitionStore::Stage(const Env& env, int uav) {
  if (env.rows() != rows_ || env.cols() != cols_ || env.num_uavs() != uavs_) {
    ThrowInput(
        "replay: the store holds {}x{} grids with {} UAVs, the environment has {}x{} "
        "with {}",
        rows_, cols_, uavs_, env.rows(), env.cols(), env.num_uavs());
  }
  SERT_CHECK(uav >= 0 && uav < uavs_);
  const int max_steps = env.world().max_steps();
  if (max_steps > std::numeric_limits<uint16_t>::max()) {
    ThrowInput("replay: episodes of {} steps exceed the store's limit of {} steps", max_steps,
               std::numeric_limits<uint16_t>::max());
  }
  if (max_steps_ != 0 && max_steps != max_steps_) {
    ThrowInput(
        "replay: the scenario's endurance changed from {} to {} steps; one replay store "
        "serves one endurance",
        max_steps_, max_steps);
  }
  max_steps_ = max_steps;
  Snapshot(env, uav, kind_, cells_, move_steps_,
           &staging_[static_cast<size_t>(uav * record_bytes_)]);
  staged_[static_cast<size_t>(uav)] = 1;
}

void TransitionStore::Commit(const Env& env) {
  const Slot slot = Slot::Of(cells_, uavs_);
  SERT_CHECK(std::find(staged_.begin(), staged_.end(), uint8_t{1}) != staged_.end());
  const int group_step = env.step() - 1;  // Step() has advanced the clock by one
  for (int i = 0; i < uavs_; ++i) {
    uint8_t* rec = &staging_[static_cast<size_t>(i * record_bytes_)];
    const world::UavStep& s = env.last_step(i);
    const bool staged = staged_[static_cast<size_t>(i)] != 0;
    if (staged) {
      SERT_CHECK(GetU16(rec + slot.step) == group_step);
    } else {
      // A failed UAV: any valid snapshot will do, it is never sampled nor merged.
      SERT_CHECK(!s.acted);
      Snapshot(env, i, kind_, cells_, move_steps_, rec);
      PutU16(rec + slot.step, static_cast<uint16_t>(group_step));
      rec[slot.flags] &= static_cast<uint8_t>(~kAlive);
    }
    const bool was_alive = (rec[slot.flags] & kAlive) != 0;
    const int action = s.acted ? static_cast<int>(s.action) : 0;
    // Staged by Label: bit 2 set, bits 0-1 the planner's move; committed as its offset from
    // the action flown (bits 2-3), so that offset 0 reads as the action itself.
    const uint8_t staged_byte = rec[slot.action];
    const int offset = (staged_byte & 4) != 0 ? ((staged_byte & 3) - action) & 3 : 0;
    rec[slot.action] = static_cast<uint8_t>((staged_byte & 0xf0) | offset << 2 | action);
    uint8_t flags = rec[slot.flags];
    if (env.terminal()) flags |= kTerminal;
    if (env.done()) flags |= kLast;
    if (was_alive && !env.alive(i)) flags |= kFailed;
    rec[slot.flags] = flags;
    const float reward = s.acted ? s.reward : 0.0f;
    std::memcpy(rec + slot.reward, &reward, sizeof reward);
  }
  WriteGroup(staging_.data());
  std::fill(staged_.begin(), staged_.end(), uint8_t{0});
  if (env.done()) WriteFinalGroup(env);
}

void TransitionStore::MarkExpert(int uav) {
  SERT_CHECK(uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  staging_[static_cast<size_t>(uav * record_bytes_ + FlagsOffset(cells_, uavs_))] |= kExpert;
}

void TransitionStore::Label(int uav, world::Move expert) {
  SERT_CHECK(uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  uint8_t* rec = &staging_[static_cast<size_t>(uav * record_bytes_)];
  rec[FlagsOffset(cells_, uavs_)] |= kExpert;
  uint8_t& action = rec[ActionOffset(cells_, uavs_)];
  action = static_cast<uint8_t>((action & 0xf0) | 4 | static_cast<int>(expert));
}

void TransitionStore::LabelSteps(int uav, const std::array<int, world::kNumMoves>& extra) {
  SERT_CHECK(move_steps_ && uav >= 0 && uav < uavs_ && staged_[static_cast<size_t>(uav)] != 0);
  uint8_t* at = &staging_[static_cast<size_t>(uav * record_bytes_ + StepsOffset(cells_, uavs_))];
  for (int m = 0; m < world::kNumMoves; ++m) {
    const int e = extra[static_cast<size_t>(m)];
    const auto nibble = static_cast<uint8_t>(e < 0 ? kNoSteps : std::min(e, kMaxExtraSteps));
    uint8_t& byte = at[m / 2];
    byte = m % 2 == 0 ? static_cast<uint8_t>((byte & 0xf0) | nibble)
                      : static_cast<uint8_t>((byte & 0x0f) | nibble << 4);
  }
}

void TransitionStore::WriteFinalGroup(const Env& env) {
  const Slot slot = Slot::Of(cells_, uavs_);
  for (int i = 0; i < uavs_; ++i) {
    uint8_t* rec = &staging_[static_cast<size_t>(i * record_bytes_)];
    Snapshot(env, i, kind_, cells_, move_steps_, rec);
    rec[slot.flags] |= kFinal;
  }
  WriteGroup(staging_.data());
}

void TransitionStore::WriteGroup(const uint8_t* group) {
  const int flags_at = FlagsOffset(cells_, uavs_);
  if (written_ == ring_groups() && (Record(head_, 0)[flags_at] & kFinal) != 0) {
    --final_groups_;
  }
  std::memcpy(Record(head_, 0), group, static_cast<size_t>(uavs_ * record_bytes_));
  if ((group[flags_at] & kFinal) != 0) ++final_groups_;
  head_ = pinned_ + (head_ - pinned_ + 1) % ring_groups();
  written_ = std::min(written_ + 1, ring_groups());
  ++committed_;
}

void TransitionStore::Pin() {
  const int flags_at = FlagsOffset(cells_, uavs_);
  if (pinned_ != 0 || committed_ != written_ || head_ != written_) {
    ThrowInput("replay: demonstrations must be pinned once, before any other experience");
  }
  if (written_ > 0 && (Record(head_ - 1, 0)[flags_at] & kFinal) == 0) {
    ThrowInput("replay: demonstrations must be whole episodes (the last one has not ended)");
  }
  if (capacity_groups_ - written_ < 2) {
    ThrowInput(
        "replay.capacity = {} UAV-transitions leaves no room beside {} demonstration steps of {} "
        "UAVs; raise it",
        capacity_groups_ * uavs_, written_, uavs_);
  }
  for (int64_t g = 0; g < written_; ++g) {
    for (int u = 0; u < uavs_; ++u) Record(g, u)[flags_at] |= kDemo;
  }
  pinned_ = written_;
  demo_groups_ = written_ - final_groups_;
  head_ = pinned_;
  written_ = 0;
  final_groups_ = 0;
  committed_ = 0;
}

// ---------------------------------------------------------------------------- reading

bool TransitionStore::Written(int64_t group) const {
  if (group < 0 || group >= capacity_groups_) return false;
  return group < pinned_ || written_ == ring_groups() || group < head_;
}

int64_t TransitionStore::newest_group() const {
  if (written_ == 0) return -1;
  return pinned_ + (head_ - pinned_ - 1 + ring_groups()) % ring_groups();
}

int64_t TransitionStore::num_transition_groups() const {
  if (written_ == 0) return 0;
  const bool newest_final = (Record(newest_group(), 0)[FlagsOffset(cells_, uavs_)] & kFinal) != 0;
  return written_ - final_groups_ - (newest_final ? 0 : 1);
}

bool TransitionStore::IsTransitionGroup(int64_t group) const {
  if (!Written(group)) return false;
  if (group >= pinned_ && group == newest_group()) return false;
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kFinal) == 0;
}

int64_t TransitionStore::SampleGroup(Rng& rng) const {
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_);
  for (;;) {
    const int64_t g = pinned_ + rng.UniformInt(n);
    if (IsTransitionGroup(g)) return g;
  }
}

int64_t TransitionStore::SampleDemoGroup(Rng& rng) const {
  SERT_CHECK(demo_groups_ > 0);
  const auto n = static_cast<uint32_t>(pinned_);
  for (;;) {
    const int64_t g = rng.UniformInt(n);
    if (IsTransitionGroup(g)) return g;
  }
}

TransitionId TransitionStore::SampleDemo(Rng& rng) const {
  SERT_CHECK(demo_groups_ > 0);
  const auto n = static_cast<uint32_t>(pinned_ * uavs_);
  for (;;) {  // planner episodes: a UAV fails only where the scenario schedules it
    const uint32_t k = rng.UniformInt(n);
    const int64_t g = k / static_cast<uint32_t>(uavs_);
    const int u = static_cast<int>(k % static_cast<uint32_t>(uavs_));
    if (IsTransitionGroup(g) && Alive(g, u)) return {g, u};
  }
}

NStepReturn TransitionStore::NStep(int64_t group, int uav, int n, float gamma,
                                   bool cut_off_label) const {
  NStepReturn out;
  int64_t cur = group;
  out.ret = Reward(cur, uav);
  float factor = 1.0f;
  int k = 1;
  while (k < n && !Last(cur) && !Terminal(cur, uav) && IsTransitionGroup(Next(cur)) &&
         (!cut_off_label || OnLabel(Next(cur), uav))) {
    cur = Next(cur);
    factor *= gamma;
    out.ret += factor * Reward(cur, uav);
    ++k;
  }
  out.boot = Next(cur);
  out.discount = factor * gamma;
  out.done = Terminal(cur, uav);
  out.steps = k;
  return out;
}

NStepReturn TransitionStore::NStepJoint(int64_t group, int n, float gamma,
                                        bool cut_off_label) const {
  const auto all_on_label = [&](int64_t g) {
    for (int u = 0; u < uavs_; ++u) {
      if (Alive(g, u) && !OnLabel(g, u)) return false;
    }
    return true;
  };
  NStepReturn out;
  int64_t cur = group;
  out.ret = JointReward(cur);
  float factor = 1.0f;
  int k = 1;
  while (k < n && !Last(cur) && IsTransitionGroup(Next(cur)) &&
         (!cut_off_label || all_on_label(Next(cur)))) {
    cur = Next(cur);
    factor *= gamma;
    out.ret += factor * JointReward(cur);
    ++k;
  }
  out.boot = Next(cur);
  out.discount = factor * gamma;
  out.done = Terminal(cur);
  out.steps = k;
  return out;
}

bool TransitionStore::OnLabel(int64_t group, int uav) const {
  if (!Expert(group, uav)) return true;
  const int flown = Action(group, uav);
  if (flown == ExpertAction(group, uav)) return true;
  return ExtraSteps(group, uav, flown) == 0;
}

TransitionId TransitionStore::SampleShared(Rng& rng) const {
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_ * uavs_);
  for (int tries = 0; tries < kMaxRejections; ++tries) {
    const uint32_t k = rng.UniformInt(n);
    const int64_t g = pinned_ + k / static_cast<uint32_t>(uavs_);
    const int u = static_cast<int>(k % static_cast<uint32_t>(uavs_));
    if (IsTransitionGroup(g) && Alive(g, u)) return {g, u};
  }
  // Rare (almost every stored UAV failed): an exact draw over the valid ones.
  int64_t count = 0;
  for (int64_t g = pinned_; g < pinned_ + written_; ++g) {
    if (!IsTransitionGroup(g)) continue;
    for (int u = 0; u < uavs_; ++u) count += Alive(g, u) ? 1 : 0;
  }
  SERT_CHECK(count > 0);
  int64_t pick = rng.UniformInt(static_cast<uint32_t>(count));
  for (int64_t g = pinned_; g < pinned_ + written_; ++g) {
    if (!IsTransitionGroup(g)) continue;
    for (int u = 0; u < uavs_; ++u) {
      if (Alive(g, u) && pick-- == 0) return {g, u};
    }
  }
  SERT_CHECK(false);
  return {};
}

TransitionId TransitionStore::SampleOwn(int uav, Rng& rng) const {
  SERT_CHECK(uav >= 0 && uav < uavs_);
  SERT_CHECK(num_transition_groups() > 0);
  const auto n = static_cast<uint32_t>(written_);
  for (int tries = 0; tries < kMaxRejections; ++tries) {
    const int64_t g = pinned_ + rng.UniformInt(n);
    if (IsTransitionGroup(g) && Alive(g, uav)) return {g, uav};
  }
  // Rare (the UAV was failed in almost every stored step): an exact draw.
  int64_t count = 0;
  const int64_t end = pinned_ + written_;
  for (int64_t g = pinned_; g < end; ++g) count += IsTransitionGroup(g) && Alive(g, uav) ? 1 : 0;
  SERT_CHECK(count > 0);
  int64_t pick = rng.UniformInt(static_cast<uint32_t>(count));
  for (int64_t g = pinned_; g < end; ++g) {
    if (IsTransitionGroup(g) && Alive(g, uav) && pick-- == 0) return {g, uav};
  }
  SERT_CHECK(false);
  return {};
}

bool TransitionStore::Alive(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & kAlive) != 0;
}

int TransitionStore::Action(int64_t group, int uav) const {
  return Record(group, uav)[ActionOffset(cells_, uavs_)] & 3;
}

int TransitionStore::ExpertAction(int64_t group, int uav) const {
  const uint8_t byte = Record(group, uav)[ActionOffset(cells_, uavs_)];
  return ((byte & 3) + (byte >> 2 & 3)) & 3;
}

int TransitionStore::ExtraSteps(int64_t group, int uav, int move) const {
  if (!move_steps_) return -1;
  const uint8_t byte = Record(group, uav)[StepsOffset(cells_, uavs_) + move / 2];
  const int nibble = move % 2 == 0 ? byte & 0x0f : byte >> 4;
  return nibble == kNoSteps ? -1 : nibble;
}

bool TransitionStore::Expert(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & kExpert) != 0;
}

uint8_t TransitionStore::LegalMask(int64_t group, int uav) const {
  return static_cast<uint8_t>(Record(group, uav)[ActionOffset(cells_, uavs_)] >> 4);
}

float TransitionStore::Reward(int64_t group, int uav) const {
  float r = 0;
  std::memcpy(&r, Record(group, uav) + RewardOffset(cells_, uavs_), sizeof r);
  return r;
}

float TransitionStore::JointReward(int64_t group) const {
  float sum = 0;
  for (int u = 0; u < uavs_; ++u) {
    if (Alive(group, u)) sum += Reward(group, u);
  }
  return sum;
}

bool TransitionStore::Terminal(int64_t group) const {
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kTerminal) != 0;
}

bool TransitionStore::Last(int64_t group) const {
  return (Record(group, 0)[FlagsOffset(cells_, uavs_)] & kLast) != 0;
}

bool TransitionStore::Terminal(int64_t group, int uav) const {
  return (Record(group, uav)[FlagsOffset(cells_, uavs_)] & (kTerminal | kFailed)) != 0;
}

int64_t TransitionStore::Next(int64_t group) const {
  if (group < pinned_) return group + 1;  // demonstrations end with a final group
  return pinned_ + (group - pinned_ + 1) % ring_groups();
}

world::LocalView TransitionStore::View(int64_t group, int uav, Pos* others, Pos* targets,
                                       Pos* from) const {
  const Slot slot = Slot::Of(cells_, uavs_);
  const uint8_t* rec = Record(group, uav);
  world::LocalView v;
  v.rows = rows_;
  v.cols = cols_;
  v.cdm = rec;
  v.self = GetPos(rec + slot.positions + 2 * uav);
  SERT_CHECK(v.self.Valid());
  for (int j = 0; j < uavs_; ++j) {
    if (j == uav) continue;
    const Pos p = GetPos(rec + slot.positions + 2 * j);
    if (p.Valid()) others[v.num_others++] = p;
  }
  for (int j = 0; j < uav; ++j) {
    const Pos t = GetPos(rec + slot.targets + 2 * j);
    if (!t.Valid()) continue;
    from[v.num_targets] = GetPos(rec + slot.positions + 2 * j);
    targets[v.num_targets++] = t;
  }
  v.others = others;
  v.targets = targets;
  v.target_from = from;
  v.endurance_left =
      1.0f - static_cast<float>(GetU16(rec + slot.step)) / static_cast<float>(max_steps_);
  v.connected = (rec[slot.flags] & kConnected) != 0;
  v.frame = frame_;
  return v;
}

void TransitionStore::EncodeLocal(int64_t group, int uav, float* out) const {
  Pos others[world::kMaxUavs];
  Pos targets[world::kMaxUavs];
  Pos from[world::kMaxUavs];
  world::EncodeLocal(View(group, uav, others, targets, from), out);
}

uint8_t TransitionStore::SafeMask(int64_t group, int uav) const {
  Pos others[world::kMaxUavs];
  Pos targets[world::kMaxUavs];
  Pos from[world::kMaxUavs];
  return world::SafeMoves(View(group, uav, others, targets, from), LegalMask(group, uav));
}

void TransitionStore::EncodeGlobal(int64_t group, float* out) const {
  const Slot slot = Slot::Of(cells_, uavs_);
  // The UGV's merged CDM, rebuilt as the max over the alive UAVs' CDMs.
  uint8_t merged[kMaxCells];
  Pos positions[world::kMaxUavs];
  std::fill(merged, merged + cells_, uint8_t{0});
  for (int u = 0; u < uavs_; ++u) {
    const uint8_t* rec = Record(group, u);
    if ((rec[slot.flags] & kAlive) == 0) {
      positions[u] = world::kNoPos;
      continue;
    }
    positions[u] = GetPos(rec + slot.positions + 2 * u);
    for (int c = 0; c < cells_; ++c) merged[c] = std::max(merged[c], rec[c]);
  }
  world::GlobalView g;
  g.rows = rows_;
  g.cols = cols_;
  g.uavs = uavs_;
  g.cdm = merged;
  g.positions = positions;
  g.endurance_left = 1.0f - static_cast<float>(GetU16(Record(group, 0) + slot.step)) /
                                static_cast<float>(max_steps_);
  world::EncodeGlobal(g, out);
}

// ---------------------------------------------------------------------------- checkpoints

void TransitionStore::Save(std::vector<uint8_t>& out) const {
  const size_t group_bytes = static_cast<size_t>(uavs_ * record_bytes_);
  constexpr size_t kHeaderBytes = sizeof kMagic + 13 * 8;
  const size_t data_bytes = group_bytes * static_cast<size_t>(pinned_ + written_);
  out.resize(kHeaderBytes + staged_.size() + staging_.size() + data_bytes);
  Writer w(out.data());
  w.Bytes(kMagic, sizeof kMagic);
  w.U64(kFormatVersion);
  w.U64(static_cast<uint64_t>(rows_));
  w.U64(static_cast<uint64_t>(cols_));
  w.U64(static_cast<uint64_t>(uavs_));
  w.U64(static_cast<uint64_t>(kind_));
  w.U64(static_cast<uint64_t>(record_bytes_));
  w.U64(static_cast<uint64_t>(capacity_groups_));
  w.U64(static_cast<uint64_t>(max_steps_));
  w.U64(static_cast<uint64_t>(head_));
  w.U64(static_cast<uint64_t>(written_));
  w.U64(static_cast<uint64_t>(pinned_));
  w.U64(static_cast<uint64_t>(demo_groups_));
  w.U64(static_cast<uint64_t>(committed_));
  w.Bytes(staged_.data(), staged_.size());
  w.Bytes(staging_.data(), staging_.size());
  // Written groups are [0, pinned_ + written_) in both cases: before the ring wraps
  // head_ == pinned_ + written_.
  w.Bytes(data_.get(), data_bytes);
  SERT_CHECK(w.written() == out.size());
}

void TransitionStore::Load(const uint8_t* data, size_t size, const std::string& source) {
  Reader r(data, size, source);
  if (std::memcmp(r.Bytes(sizeof kMagic), kMagic, sizeof kMagic) != 0) {
    ThrowInput("{}: not a SERT replay buffer (bad magic)", source);
  }
  const uint64_t version = r.U64();
  if (version != kFormatVersion && version != 1) {
    ThrowInput("{}: replay buffer format {} (this build reads {})", source, version,
               kFormatVersion);
  }
  const int64_t rows = r.I64();
  const int64_t cols = r.I64();
  const int64_t uavs = r.I64();
  const int64_t kind = r.I64();
  const int64_t record_bytes = r.I64();
  const int64_t capacity_groups = r.I64();
  if (rows != rows_ || cols != cols_ || uavs != uavs_ || kind != static_cast<int64_t>(kind_) ||
      record_bytes != record_bytes_ || capacity_groups != capacity_groups_) {
    ThrowInput(
        "{}: replay buffer of a {}x{} grid, {} UAVs, kind {}, {} groups of {}-byte records "
        "does not match this store ({}x{}, {} UAVs, {} observations, {} groups of {} bytes)",
        source, rows, cols, uavs, kind, capacity_groups, record_bytes, rows_, cols_, uavs_,
        KindName(kind_), capacity_groups_, record_bytes_);
  }
  const int64_t max_steps = r.I64();
  const int64_t head = r.I64();
  const int64_t written = r.I64();
  // Format 1 had no demonstration prefix.
  const int64_t pinned = version == 1 ? 0 : r.I64();
  const int64_t demo_groups = version == 1 ? 0 : r.I64();
  const int64_t committed = version == 1 ? written : r.I64();
  const int64_t ring = capacity_groups_ - pinned;
  if (max_steps < 0 || max_steps > std::numeric_limits<uint16_t>::max() || pinned < 0 || ring < 2 ||
      demo_groups < 0 || demo_groups > pinned || head < pinned || head >= capacity_groups_ ||
      written < 0 || written > ring || committed < written ||
      (written < ring && written != head - pinned) || (written + pinned > 0 && max_steps == 0)) {
    ThrowInput(
        "{}: corrupt replay buffer (max_steps {}, head {}, written {}, pinned {}, capacity {})",
        source, max_steps, head, written, pinned, capacity_groups_);
  }
  const size_t group_bytes = static_cast<size_t>(uavs_ * record_bytes_);
  const uint8_t* staged = r.Bytes(staged_.size());
  const uint8_t* staging = r.Bytes(staging_.size());
  const size_t data_bytes = group_bytes * static_cast<size_t>(pinned + written);
  const uint8_t* records = r.Bytes(data_bytes);
  if (r.left() != 0) {
    ThrowInput("{}: {} unexpected bytes after the replay buffer", source, r.left());
  }
  // Positions index the grid when encoded: reject any outside it.
  const Slot slot = Slot::Of(cells_, uavs_);
  auto check_positions = [&](const uint8_t* rec) {
    for (int k = 0; k < 2 * uavs_; ++k) {
      const uint8_t* p = rec + slot.positions + 2 * k;  // positions and targets are adjacent
      const bool none = p[0] == kNoByte && p[1] == kNoByte;
      if (!none && (p[0] >= rows_ || p[1] >= cols_)) {
        ThrowInput("{}: corrupt replay buffer (position [{}, {}] outside the {}x{} grid)", source,
                   p[0], p[1], rows_, cols_);
      }
    }
  };
  int64_t finals = 0, pinned_finals = 0;
  for (int64_t g = 0; g < pinned + written; ++g) {
    for (int u = 0; u < uavs_; ++u) {
      const uint8_t* rec = records + (g * uavs_ + u) * record_bytes_;
      check_positions(rec);
      if (!GetPos(rec + slot.positions + 2 * u).Valid()) {
        ThrowInput("{}: corrupt replay buffer (group {} has no position for UAV {})", source, g, u);
      }
    }
    const bool final = (records[g * uavs_ * record_bytes_ + slot.flags] & kFinal) != 0;
    (g < pinned ? pinned_finals : finals) += final ? 1 : 0;
  }
  if (pinned - pinned_finals != demo_groups) {
    ThrowInput("{}: corrupt replay buffer ({} demonstration groups, {} recorded)", source,
               pinned - pinned_finals, demo_groups);
  }
  for (int u = 0; u < uavs_; ++u) {
    if (staged[u] > 1) ThrowInput("{}: corrupt replay buffer (staging flags)", source);
    if (staged[u] != 0) check_positions(staging + u * record_bytes_);
  }
  std::copy(staged, staged + staged_.size(), staged_.begin());
  std::copy(staging, staging + staging_.size(), staging_.begin());
  std::memcpy(data_.get(), records, data_bytes);
  max_steps_ = static_cast<int>(max_steps);
  head_ = head;
  written_ = written;
  final_groups_ = finals;
  pinned_ = pinned;
  demo_groups_ = demo_groups;
  committed_ = committed;
}

}  // namespace sert::replay
