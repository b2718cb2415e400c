// A one-line progress display with ETA for long runs. It draws only when stdout is a
// terminal and the run has lasted longer than half a second, so scripted and CI runs
// stay quiet and short runs print nothing.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace sert {

class Progress {
 public:
  // `total` units of work; `enabled` defaults to "stdout is a terminal".
  Progress(std::string label, int64_t total);
  Progress(std::string label, int64_t total, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Reports `done` units finished; `extra` is appended (e.g. "success 93%").
  void Update(int64_t done, std::string_view extra = {});
  // Clears the line.
  void Finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  int64_t total_;
  bool enabled_;
  bool drawn_ = false;
  Clock::time_point start_;
  Clock::time_point last_draw_;
};

// "1:05:03" or "4:07" for a duration in seconds.
std::string FormatDuration(double seconds);

}  // namespace sert
