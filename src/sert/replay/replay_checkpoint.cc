// The replay store's checkpoint format (transition_store.h; DESIGN.md §4 "Storage", the
// checkpoints of train/trainer.h): the exact state of a store, so that a resumed run is
// identical to an uninterrupted one. Little-endian, in order: the magic "SERTRPL1", the format
// version (2; format 1, without the demonstration prefix, still reads), the grid, fleet,
// observation kind, record size and capacity that must match the store it loads into, the
// ring's counters, the staged group, and the written groups' records (transition_record.h).
// Loading checks every count and every stored position before it changes the store, so a
// damaged file is one InputError naming it.
#include <algorithm>
#include <cstring>
#include <limits>

#include "sert/core/error.h"
#include "sert/replay/transition_record.h"
#include "sert/replay/transition_store.h"

namespace sert::replay {

using record::GetPos;
using record::kNoByte;

namespace {

constexpr char kMagic[8] = {'S', 'E', 'R', 'T', 'R', 'P', 'L', '1'};
constexpr uint32_t kFormatVersion = 2;  // 2: the demonstration prefix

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
  // Positions index the grid when encoded: reject any outside it (a sized store's snapshot
  // on its own grid, which must fit the store's).
  const Slot slot = Slot::Of(cells_, uavs_);
  auto check_positions = [&](const uint8_t* rec) {
    int rows = rows_, cols = cols_;
    if (sized_) {
      rows = rec[record::SizeOffset(cells_, uavs_, move_steps_)];
      cols = rec[record::SizeOffset(cells_, uavs_, move_steps_) + 1];
      if (rows < 1 || rows > rows_ || cols < 1 || cols > cols_) {
        ThrowInput("{}: corrupt replay buffer (a {}x{} snapshot in a store of up to {}x{})", source,
                   rows, cols, rows_, cols_);
      }
    }
    for (int k = 0; k < 2 * uavs_; ++k) {
      const uint8_t* p = rec + slot.positions + 2 * k;  // positions and targets are adjacent
      const bool none = p[0] == kNoByte && p[1] == kNoByte;
      if (!none && (p[0] >= rows || p[1] >= cols)) {
        ThrowInput("{}: corrupt replay buffer (position [{}, {}] outside the {}x{} grid)", source,
                   p[0], p[1], rows, cols);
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
