// The sample statistics of core/stats.h (DESIGN.md §6): mean, n − 1 standard deviation, min
// and max, as the summaries report them.
#include "sert/core/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace sert {
namespace {

TEST(SampleStats, MeanStdMinMax) {
  const std::vector<double> xs = {4, 1, 3, 2};
  const SampleStats s = Describe(xs);
  EXPECT_EQ(s.n, 4);
  EXPECT_EQ(s.mean, 2.5);  // exact: 10 / 4
  // Σ (x − 2.5)² = 5, over n − 1 = 3; one rounding of the quotient and one of the root.
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(5.0 / 3.0));
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 4);
}

TEST(SampleStats, OneValueHasNoSpreadAndNoneIsAllZero) {
  const std::vector<double> one = {-7.5};
  const SampleStats s = Describe(one);
  EXPECT_EQ(s.n, 1);
  EXPECT_EQ(s.mean, -7.5);
  EXPECT_EQ(s.std, 0);
  EXPECT_EQ(s.min, -7.5);
  EXPECT_EQ(s.max, -7.5);
  const SampleStats none = Describe({});
  EXPECT_EQ(none.n, 0);
  EXPECT_EQ(none.mean, 0);
  EXPECT_EQ(none.std, 0);
}

}  // namespace
}  // namespace sert
