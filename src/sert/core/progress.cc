// See progress.h.
#include "sert/core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

namespace sert {

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0)) seconds = 0;
  const auto s = static_cast<int64_t>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

Progress::Progress(std::string label, int64_t total)
    : Progress(std::move(label), total, ::isatty(STDOUT_FILENO) != 0) {}

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      start_(Clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(int64_t done, std::string_view extra) {
  if (!enabled_) return;
  const auto now = Clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < 0.5 || (drawn_ && now - last_draw_ < std::chrono::milliseconds(100))) return;
  last_draw_ = now;
  drawn_ = true;
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0;
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stdout, "\r\033[K%s [%s] %lld/%lld %3.0f%% %s ETA %s %.*s", label_.c_str(),
               bar.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
               frac * 100, FormatDuration(elapsed).c_str(), FormatDuration(eta).c_str(),
               static_cast<int>(extra.size()), extra.data());
  std::fflush(stdout);
}

void Progress::Finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stdout, "\r\033[K");
    std::fflush(stdout);
  }
  drawn_ = false;
}

}  // namespace sert
