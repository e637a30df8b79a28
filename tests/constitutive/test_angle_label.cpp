// Angles in human-readable output (angle_label.hpp, docs/cli.md "Labels").
#include "lode/constitutive/angle_label.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {

using lode::AngleLabel;
using lode::DegreesText;
using lode::DisplayWidth;

TEST(AngleLabel, WholeDegreesHaveNoDecimalsAndATrueMinus) {
  EXPECT_EQ(AngleLabel("θ_D", -15.0), "θ_D = \u221215°");
  EXPECT_EQ(AngleLabel("θ_D", 30.0), "θ_D = 30°");
  EXPECT_EQ(DegreesText(-15.000000), "\u221215");
}

TEST(AngleLabel, NoNegativeZero) {
  EXPECT_EQ(AngleLabel("θ_D", -0.0), "θ_D = 0°");
  EXPECT_EQ(DegreesText(-1e-12), "0");
  EXPECT_EQ(DegreesText(-0.004), "0");  // rounds to 0 at 2 decimals
  EXPECT_EQ(DegreesText(-0.005001), "\u22120.01");
}

TEST(AngleLabel, RoundsToTheGivenDecimalsAndDropsTrailingZeros) {
  EXPECT_EQ(DegreesText(27.366), "27.37");
  EXPECT_EQ(DegreesText(27.364), "27.36");
  EXPECT_EQ(DegreesText(-19.7824), "\u221219.78");
  EXPECT_EQ(DegreesText(0.1), "0.1");
  EXPECT_EQ(DegreesText(12.3456789, 4), "12.3457");
  EXPECT_EQ(DegreesText(12.6, 0), "13");
  EXPECT_EQ(DegreesText(12.5, 99), "12.5");  // decimals clamped to 6
}

TEST(AngleLabel, WithStandardError) {
  EXPECT_EQ(AngleLabel("θ_σ", -19.7824, 0.1234), "θ_σ = \u221219.78 ± 0.12°");
}

TEST(AngleLabel, NotFinite) {
  EXPECT_EQ(DegreesText(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(DegreesText(-std::numeric_limits<double>::infinity()), "\u2212inf");
}

TEST(AngleLabel, DisplayWidthCountsCodePoints) {
  EXPECT_EQ(DisplayWidth("θ_D = \u221215°"), 10u);
  EXPECT_EQ(DisplayWidth("abc"), 3u);
}

}  // namespace
