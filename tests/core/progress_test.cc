// The progress line: duration formatting, silence when disabled or short, the drawn line.
#include "sert/core/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace sert {
namespace {

TEST(Progress, FormatDuration) {
  EXPECT_EQ(FormatDuration(0), "0:00");
  EXPECT_EQ(FormatDuration(59.4), "0:59");
  EXPECT_EQ(FormatDuration(59.6), "1:00");
  EXPECT_EQ(FormatDuration(65), "1:05");
  EXPECT_EQ(FormatDuration(3599), "59:59");
  EXPECT_EQ(FormatDuration(3600), "1:00:00");
  EXPECT_EQ(FormatDuration(3903), "1:05:03");
  EXPECT_EQ(FormatDuration(-5), "0:00");
  EXPECT_EQ(FormatDuration(std::nan("")), "0:00");
}

TEST(Progress, DisabledPrintsNothing) {
  ::testing::internal::CaptureStdout();
  {
    Progress p("train", 10, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(520));
    p.Update(5, "x");
    p.Finish();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
}

TEST(Progress, DrawsAfterHalfASecondAndClearsTheLine) {
  ::testing::internal::CaptureStdout();
  {
    Progress p("eval", 10, true);
    p.Update(1);  // too early: nothing
    std::this_thread::sleep_for(std::chrono::milliseconds(520));
    p.Update(5, "success 93%");
    p.Update(6);  // within 100 ms of the last draw: nothing
  }               // the destructor clears the line
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(
      out.rfind("\r\033[Keval [############............] 5/10  50% 0:01 ETA 0:01 success 93%", 0),
      0u)
      << out;
  EXPECT_EQ(out.substr(out.size() - 4), "\r\033[K");
  EXPECT_EQ(out.find("6/10"), std::string::npos);
}

}  // namespace
}  // namespace sert
