// IDA* over joint coverage states (see exact_search.h).
#include "sert/planners/exact_search.h"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>

#include "sert/core/error.h"
#include "sert/planners/grid_search.h"

namespace sert::planners {

namespace {

constexpr int kFound = -1;
constexpr int kNoBound = std::numeric_limits<int>::max();
constexpr int kCellBits = 6;  // a cell number < kMaxExactCells

// The UAVs' cells in ascending order, packed: the state's key up to a permutation of UAVs.
uint64_t SortedCells(const uint8_t* pos, int n) {
  std::array<uint8_t, kMaxExactUavs> s{};
  for (int i = 0; i < n; ++i) {  // insertion sort: n <= 4
    int j = i;
    for (; j > 0 && s[static_cast<size_t>(j - 1)] > pos[i]; --j) {
      s[static_cast<size_t>(j)] = s[static_cast<size_t>(j - 1)];
    }
    s[static_cast<size_t>(j)] = pos[i];
  }
  uint64_t key = 0;
  for (int i = 0; i < n; ++i) key = (key << kCellBits) | s[static_cast<size_t>(i)];
  return key;
}

uint64_t Mix(uint64_t x) {  // splitmix64's finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

// Lower bounds on the steps still needed, learned from failed subtrees. Four-way buckets;
// an entry is (mask, cells | bound << 48 | epoch << 56); entries of an older search (another
// epoch) read as empty, so a new search needs no clearing.
class ExactSearch::Table {
 public:
  static constexpr size_t kBuckets = size_t{1} << 18;  // 16 MiB
  static constexpr int kWays = 4;

  Table() : entries_(kBuckets * kWays) {}

  void NewSearch() {
    if (++epoch_ == 0) {  // wrapped: forget every entry for good
      std::fill(entries_.begin(), entries_.end(), Entry{});
      epoch_ = 1;
    }
  }

  int Get(uint64_t mask, uint64_t cells) const {
    const Entry* b = Bucket(mask, cells);
    for (int w = 0; w < kWays; ++w) {
      if (b[w].mask == mask && Matches(b[w].meta, cells))
        return static_cast<int>(b[w].meta >> 48) & 0xff;
    }
    return 0;
  }

  void Raise(uint64_t mask, uint64_t cells, int bound) {
    const auto value = static_cast<uint64_t>(std::clamp(bound, 0, 255));
    Entry* b = Bucket(mask, cells);
    int victim = 0;
    int victim_value = 256;
    for (int w = 0; w < kWays; ++w) {
      if (b[w].mask == mask && Matches(b[w].meta, cells)) {
        const uint64_t old = (b[w].meta >> 48) & 0xff;
        if (value > old) b[w].meta = Pack(cells, value);
        return;
      }
      // Replace an entry of another search first, else the weakest bound.
      const int v = Epoch(b[w].meta) != epoch_ ? -1 : static_cast<int>(b[w].meta >> 48) & 0xff;
      if (v < victim_value) {
        victim = w;
        victim_value = v;
      }
    }
    b[victim] = {mask, Pack(cells, value)};
  }

 private:
  struct Entry {
    uint64_t mask = 0;
    uint64_t meta = 0;  // epoch 0: empty
  };
  static constexpr uint64_t kCellsMask = (uint64_t{1} << 48) - 1;

  const Entry* Bucket(uint64_t mask, uint64_t cells) const {
    return &entries_[(Mix(mask ^ Mix(cells)) & (kBuckets - 1)) * kWays];
  }
  Entry* Bucket(uint64_t mask, uint64_t cells) {
    return &entries_[(Mix(mask ^ Mix(cells)) & (kBuckets - 1)) * kWays];
  }
  static uint8_t Epoch(uint64_t meta) { return static_cast<uint8_t>(meta >> 56); }
  bool Matches(uint64_t meta, uint64_t cells) const {
    return Epoch(meta) == epoch_ && (meta & kCellsMask) == cells;
  }
  uint64_t Pack(uint64_t cells, uint64_t value) const {
    return cells | value << 48 | uint64_t{epoch_} << 56;
  }

  std::vector<Entry> entries_;
  uint8_t epoch_ = 0;
};

struct ExactSearch::Child {
  uint64_t mask = 0;
  uint64_t cells = 0;  // SortedCells
  std::array<uint8_t, kMaxExactUavs> pos{};
  std::array<world::Move, kMaxExactUavs> move{};
  int h = 0;
  int gained = 0;  // new cells
  int exits = 0;   // uncovered neighbours of the UAVs' cells
  int order = 0;   // of the joint move among its siblings
  bool cycle = false;
};

ExactSearch::ExactSearch() : table_(std::make_unique<Table>()) {}
ExactSearch::~ExactSearch() = default;

ExactPlan ExactSearch::Solve(const ExactRequest& request) {
  SERT_CHECK(request.truth != nullptr);
  const world::GridMap& truth = *request.truth;
  const int n = static_cast<int>(request.positions.size());
  if (n < 1) ThrowInput("the exact search needs at least one UAV");
  for (const world::Pos p : request.positions) {
    if (!truth.InBounds(p) || truth.Blocked(p)) {
      ThrowInput("the exact search: UAV cell [{}, {}] is not a free cell of the {}x{} map", p.row,
                 p.col, truth.rows(), truth.cols());
    }
  }
  GridBfs reach(truth.rows(), truth.cols());
  reach.Run(request.positions, FreeCells(truth));
  const int f = reach.num_reached();
  if (f > kMaxExactFreeCells || f * n > kMaxExactCellsTimesUavs || n > kMaxExactUavs) {
    ThrowInput(
        "the exact search (planner '{}') handles at most {} free cells, free cells x UAVs "
        "<= {} and {} UAVs; this episode has {} reachable free cells x {} UAVs = {}",
        request.planner, kMaxExactFreeCells, kMaxExactCellsTimesUavs, kMaxExactUavs, f, n, f * n);
  }
  const ExactModel model(truth, request.positions, request.mask_obstacle_moves);
  model_ = &model;
  n_ = n;
  all_ = model.all_cells();
  int joint = 1;
  for (int i = 0; i < n; ++i) joint *= world::kNumMoves;
  max_children_ = joint;

  // The root.
  std::array<uint8_t, kMaxExactUavs> root{};
  uint64_t mask = 0;
  for (int i = 0; i < n; ++i) {
    const world::Pos p = request.positions[static_cast<size_t>(i)];
    const int c = model.CellOf(p);
    SERT_CHECK(c >= 0);
    for (int j = 0; j < i; ++j) SERT_CHECK(root[static_cast<size_t>(j)] != c);
    root[static_cast<size_t>(i)] = static_cast<uint8_t>(c);
    mask |= uint64_t{1} << c;
  }
  for (const int k : request.covered) {
    const int c = model.CellOf(truth.At(k));
    if (c >= 0) mask |= uint64_t{1} << c;
  }

  ExactPlan plan;
  const int max_steps = std::min(request.max_steps, kMaxExactPlanSteps);
  const int h0 = model.RemainingSteps(root.data(), n, all_ & ~mask, max_steps);
  plan.first_bound = h0;
  auto no_plan_within = [&] {
    ThrowInput(
        "the exact search (planner '{}') found no joint plan that covers the {} reachable "
        "cells within {} steps ({})",
        request.planner, f, max_steps,
        max_steps < request.max_steps ? "its limit" : "the endurance");
  };
  if (h0 > max_steps) no_plan_within();

  table_->NewSearch();
  expanded_ = 0;
  joint_moves_ = 0;
  max_joint_moves_ = request.max_joint_moves;
  uav_collisions_ = request.uav_collisions;
  planner_ = request.planner;
  for (int bound = h0;;) {
    ++plan.iterations;
    const auto depths = static_cast<size_t>(bound) + 1;
    path_pos_.assign(depths * kMaxExactUavs, 0);
    path_mask_.assign(depths, 0);
    path_key_.assign(depths, 0);
    path_move_.assign(depths * kMaxExactUavs, world::Move::kUp);
    children_.resize(depths * static_cast<size_t>(max_children_));
    num_children_.assign(depths, 0);
    std::copy(root.begin(), root.end(), path_pos_.begin());
    path_mask_[0] = mask;
    path_key_[0] = SortedCells(root.data(), n);

    cut_ = false;
    const int result = bound == 0 ? kFound : Dfs(0, bound);
    if (result == kFound) {
      plan.steps = bound;
      plan.expanded = expanded_;
      plan.joint_moves = joint_moves_;
      for (int d = 1; d <= bound; ++d) {
        for (int i = 0; i < n; ++i) {
          const size_t at = static_cast<size_t>(d) * kMaxExactUavs + static_cast<size_t>(i);
          plan.moves.push_back(path_move_[at]);
          plan.positions.push_back(model.PosOf(path_pos_[at]));
        }
      }
      model_ = nullptr;
      return plan;
    }
    if (!cut_) {
      ThrowInput(
          "the exact search (planner '{}') found no joint plan that covers the {} "
          "reachable cells: the collision rules trap the fleet",
          request.planner, f);
    }
    bound = std::max(bound + 1, result);
    if (bound > max_steps) no_plan_within();
  }
}

void ExactSearch::Expand(int depth, int bound) {
  const ExactModel& model = *model_;
  const int n = n_;
  const uint8_t* pos = &path_pos_[static_cast<size_t>(depth) * kMaxExactUavs];
  const uint64_t mask = path_mask_[static_cast<size_t>(depth)];
  Child* out = &children_[static_cast<size_t>(depth) * static_cast<size_t>(max_children_)];
  int count = 0;

  // Every joint choice of options (an odometer over the UAVs' option lists).
  std::array<std::span<const ExactModel::Option>, kMaxExactUavs> options;
  std::array<int, kMaxExactUavs> digit{};
  for (int i = 0; i < n; ++i) options[static_cast<size_t>(i)] = model.Options(pos[i]);
  num_children_[static_cast<size_t>(depth)] = 0;
  for (int i = 0; i < n; ++i) {
    if (options[static_cast<size_t>(i)].empty()) return;  // a 1 x 1 map: no move at all
  }
  std::array<int8_t, kMaxExactUavs> target{};
  std::array<bool, kMaxExactUavs> blocked{};
  for (;;) {
    Child& c = out[count];
    for (int i = 0; i < n; ++i) {
      const auto& o =
          options[static_cast<size_t>(i)][static_cast<size_t>(digit[static_cast<size_t>(i)])];
      target[static_cast<size_t>(i)] = o.target;
      c.move[static_cast<size_t>(i)] = o.move;
    }
    ExactModel::Resolve(n, pos, target.data(), c.pos.data(), blocked.data(), uav_collisions_);
    uint64_t next = mask;
    for (int i = 0; i < n; ++i) next |= uint64_t{1} << c.pos[static_cast<size_t>(i)];
    c.mask = next;
    c.cells = SortedCells(c.pos.data(), n);
    c.gained = std::popcount(next & ~mask);
    c.order = count++;
    int i = 0;
    while (i < n && ++digit[static_cast<size_t>(i)] ==
                        static_cast<int>(options[static_cast<size_t>(i)].size())) {
      digit[static_cast<size_t>(i)] = 0;
      ++i;
    }
    if (i == n) break;
  }
  joint_moves_ += count;
  // Keep the first joint move of each distinct successor.
  std::sort(out, out + count, [](const Child& a, const Child& b) {
    if (a.mask != b.mask) return a.mask < b.mask;
    if (a.cells != b.cells) return a.cells < b.cells;
    return a.order < b.order;
  });
  count = static_cast<int>(std::unique(out, out + count,
                                       [](const Child& a, const Child& b) {
                                         return a.mask == b.mask && a.cells == b.cells;
                                       }) -
                           out);

  const int limit = bound - depth - 1;
  for (int k = 0; k < count; ++k) {
    Child& c = out[k];
    // A state already on the path (the mask only grows, so look back while it is the same).
    c.cycle = false;
    for (int d = depth; d >= 0 && path_mask_[static_cast<size_t>(d)] == c.mask; --d) {
      if (path_key_[static_cast<size_t>(d)] == c.cells) {
        c.cycle = true;
        break;
      }
    }
    const uint64_t uncovered = all_ & ~c.mask;
    c.h = model.RemainingSteps(c.pos.data(), n, uncovered, limit);
    if (c.h <= limit) c.h = std::max(c.h, table_->Get(c.mask, c.cells));
    c.exits = 0;
    for (int i = 0; i < n; ++i) {
      c.exits += std::popcount(model.Neighbours(c.pos[static_cast<size_t>(i)]) & uncovered);
    }
  }
  // Most promising first: least bound, then most new cells, then fewest ways on (hugging
  // what is covered leaves no holes behind, as in Warnsdorff's rule), then a fixed order.
  std::sort(out, out + count, [](const Child& a, const Child& b) {
    if (a.h != b.h) return a.h < b.h;
    if (a.gained != b.gained) return a.gained > b.gained;
    if (a.exits != b.exits) return a.exits < b.exits;
    if (a.mask != b.mask) return a.mask < b.mask;
    return a.cells < b.cells;
  });
  num_children_[static_cast<size_t>(depth)] = count;
}

int ExactSearch::Dfs(int depth, int bound) {
  ++expanded_;
  if (joint_moves_ > max_joint_moves_) {
    ThrowInput(
        "the exact search (planner '{}') gave up after {} joint moves from {} states (its "
        "limit is {} joint moves); this instance is too hard for it",
        planner_, joint_moves_, expanded_, max_joint_moves_);
  }
  Expand(depth, bound);
  const Child* kids = &children_[static_cast<size_t>(depth) * static_cast<size_t>(max_children_)];
  const int count = num_children_[static_cast<size_t>(depth)];
  int least = kNoBound;
  for (int k = 0; k < count; ++k) {
    const Child& c = kids[k];
    if (c.h >= ExactModel::kUnreachable) continue;
    const int f = depth + 1 + c.h;
    if (c.cycle) {
      // Not searched again, but its bound still limits what this state needs.
      least = std::min(least, f);
      continue;
    }
    if (f > bound) {
      cut_ = true;
      least = std::min(least, f);
      continue;
    }
    const auto next = static_cast<size_t>(depth) + 1;
    std::copy(c.pos.begin(), c.pos.end(), &path_pos_[next * kMaxExactUavs]);
    std::copy(c.move.begin(), c.move.end(), &path_move_[next * kMaxExactUavs]);
    path_mask_[next] = c.mask;
    path_key_[next] = c.cells;
    if (c.mask == all_) return kFound;
    const int r = Dfs(depth + 1, bound);
    if (r == kFound) return kFound;
    least = std::min(least, r);
  }
  if (least != kNoBound) {
    table_->Raise(path_mask_[static_cast<size_t>(depth)], path_key_[static_cast<size_t>(depth)],
                  least - depth);
  }
  return least;
}

}  // namespace sert::planners
