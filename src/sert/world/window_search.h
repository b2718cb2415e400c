// Internal to the window frame (world/window_observation.cc, world/window_crop.cc; DESIGN.md
// §4 "Window observation"): its path-distance search over one CDM, and the frame encoded with
// the searches on a view's grid, which the crop of a large grid calls on the crop.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "sert/core/error.h"
#include "sert/world/grid_search.h"
#include "sert/world/observation.h"

namespace sert::world::window {

inline constexpr uint8_t kCovered = static_cast<uint8_t>(Cell::kCovered);
inline constexpr uint8_t kObstacle = static_cast<uint8_t>(Cell::kObstacle);

// Path distances through the cells of one CDM not known to be obstacles: BitRowsBfs where the
// grid has at most 64 columns, GridBfs beyond (the same distances either way).
class WindowSearch {
 public:
  void SetGrid(int rows, int cols, const uint8_t* cdm) {
    cdm_ = cdm;
    bits_ok_ = cols <= BitRowsBfs::kMaxCols;
    if (bits_ok_) {
      rows_.resize(std::max(rows_.size(), static_cast<size_t>(rows)));
      for (int r = 0; r < rows; ++r) rows_[static_cast<size_t>(r)] = ~EqualBits(cdm + r * cols, cols, kObstacle);
      bits_.SetGridRows(rows, cols, rows_.data());
    } else if (bfs_.rows() != rows || bfs_.cols() != cols) {
      bfs_.Resize(rows, cols);
    }
  }

  // dist[c] from the nearest of `sources` (cell indices), kUnreached where none reaches; with
  // `stop_near` >= 0 only the distances at that cell and its four neighbours are promised.
  void Run(std::span<const int> sources, int* dist, int stop_near = -1,
           std::span<const BitRowsBfs::Seed> seeds = {}) {
    if (bits_ok_) {
      bits_.Run(sources, seeds, dist, stop_near);
      return;
    }
    SERT_CHECK(seeds.empty());  // crops are searched bit-parallel
    const uint8_t* cdm = cdm_;
    bfs_.RunFromCells(sources, [cdm](int, int to) { return cdm[to] != kObstacle; });
    std::copy(bfs_.distances().begin(), bfs_.distances().end(), dist);
  }

  bool bits() const { return bits_ok_; }

  // Bit-parallel only: the UAV at cell `self` against the other UAVs at `others`
  // (BitRowsBfs::Contest): self_dist and other_dist inside `window`, and `mine` inside `near`,
  // the distances from the cells left to cover of the UAV's share (nearer it than every
  // other, ties included). Returns false, leaving `mine`, when the UAV has no such cell.
  bool ShareSplit(int self, std::span<const int> others, const BitRowsBfs::Window& window,
                  int* self_dist, int* other_dist, const BitRowsBfs::Window& near, int* mine) {
    const int rows = bits_.rows(), cols = bits_.cols();
    for (auto* v : {&own_, &rival_, &owned_, &rival_seen_})
      v->resize(std::max(v->size(), static_cast<size_t>(rows)));
    std::fill_n(own_.begin(), rows, uint64_t{0});
    std::fill_n(rival_.begin(), rows, uint64_t{0});
    own_[static_cast<size_t>(self / cols)] |= uint64_t{1} << (self % cols);
    for (const int o : others) rival_[static_cast<size_t>(o / cols)] |= uint64_t{1} << (o % cols);
    bits_.Contest(own_.data(), rival_.data(), window, self_dist, other_dist, owned_.data(),
                  rival_seen_.data());
    bool any = false;
    for (int r = 0; r < rows; ++r) {
      const auto k = static_cast<size_t>(r);
      own_[k] = (owned_[k] | ~rival_seen_[k]) & EqualBits(cdm_ + r * cols, cols, 0);
      any |= own_[k] != 0;
    }
    if (any) bits_.RunRowsIn(own_.data(), {}, mine, near);
    return any;
  }

  // dist[c] from the cells c where is_source(c); stop_near as in Run.
  template <class IsSource>
  void RunWhere(IsSource&& is_source, int* sources, int* dist, int stop_near = -1) {
    const int rows = bits_ok_ ? bits_.rows() : bfs_.rows();
    const int cols = bits_ok_ ? bits_.cols() : bfs_.cols();
    if (bits_ok_) {
      for (int r = 0; r < rows; ++r) {
        uint64_t bits = 0;
        for (int k = 0; k < cols; ++k) bits |= static_cast<uint64_t>(is_source(r * cols + k)) << k;
        rows_[static_cast<size_t>(r)] = bits;
      }
      bits_.RunRows(rows_.data(), {}, dist, stop_near);
      return;
    }
    int n = 0;
    for (int c = 0; c < rows * cols; ++c) {
      if (is_source(c)) sources[n++] = c;
    }
    Run({sources, static_cast<size_t>(n)}, dist, stop_near);
  }

  // dist[c] from the cells left to cover (neither covered nor known obstacles) and `seeds`.
  // With `window` (row1 >= row0), dist is wanted only inside it (BitRowsBfs::RunRowsIn).
  void RunFromLeft(int* sources, int* dist, std::span<const BitRowsBfs::Seed> seeds,
                   const BitRowsBfs::Window& window = {}) {
    const int rows = bits_ok_ ? bits_.rows() : bfs_.rows();
    const int cols = bits_ok_ ? bits_.cols() : bfs_.cols();
    if (bits_ok_) {
      for (int r = 0; r < rows; ++r) rows_[static_cast<size_t>(r)] = EqualBits(cdm_ + r * cols, cols, 0);
      if (window.row1 >= window.row0) {
        bits_.RunRowsIn(rows_.data(), seeds, dist, window);
      } else {
        bits_.RunRows(rows_.data(), seeds, dist);
      }
      return;
    }
    int n = 0;
    for (int c = 0; c < rows * cols; ++c) {
      if (cdm_[c] != kObstacle && cdm_[c] != kCovered) sources[n++] = c;
    }
    Run({sources, static_cast<size_t>(n)}, dist, -1, seeds);
  }

 private:
  const uint8_t* cdm_ = nullptr;
  bool bits_ok_ = true;
  BitRowsBfs bits_;
  std::vector<uint64_t> rows_;  // one word per row: passable cells, then sources
  std::vector<uint64_t> own_, rival_, owned_, rival_seen_;  // ShareSplit's rows
  GridBfs bfs_;
};

// The window frame of `v` (EncodeWindow's output) with the searches on v's grid: the whole
// grid, or a crop of it with `seeds` on the crop's border (window_crop.cc).
void EncodeOn(const LocalView& v, std::span<const BitRowsBfs::Seed> seeds, float* out);

}  // namespace sert::world::window
