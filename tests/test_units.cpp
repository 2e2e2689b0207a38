#include <gtest/gtest.h>

#include <numbers>

#include "vsaopt/io/units.hpp"

namespace vsaopt::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Units, AnglesAndVelocitiesConvertToSi) {
  EXPECT_DOUBLE_EQ(*parse_quantity("9 deg", Dimension::angle), 9 * kDeg);
  EXPECT_DOUBLE_EQ(*parse_quantity("9deg", Dimension::angle), 9 * kDeg);
  EXPECT_DOUBLE_EQ(*parse_quantity("0.157", Dimension::angle), 0.157);
  EXPECT_DOUBLE_EQ(*parse_quantity("157 mrad", Dimension::angle), 0.157);
  EXPECT_DOUBLE_EQ(*parse_quantity("65 deg/s", Dimension::angular_velocity), 65 * kDeg);
  EXPECT_DOUBLE_EQ(*parse_quantity("60 rpm", Dimension::angular_velocity), 2 * std::numbers::pi);
  EXPECT_DOUBLE_EQ(*parse_quantity("-1.5e-1 rad/s", Dimension::angular_velocity), -0.15);
  EXPECT_DOUBLE_EQ(*parse_quantity("250ms", Dimension::time), 0.25);
  EXPECT_DOUBLE_EQ(*parse_quantity(" +2 s ", Dimension::time), 2.0);
}

TEST(Units, WrongUnitsAndNonNumbersAreRejected) {
  EXPECT_FALSE(parse_quantity("9 deg/s", Dimension::angle));
  EXPECT_FALSE(parse_quantity("9 s", Dimension::angular_velocity));
  EXPECT_FALSE(parse_quantity("9 deg", Dimension::plain));
  EXPECT_FALSE(parse_quantity("nan", Dimension::plain));
  EXPECT_FALSE(parse_quantity("inf deg", Dimension::angle));
  EXPECT_FALSE(parse_quantity("1e999", Dimension::plain));
  EXPECT_FALSE(parse_quantity("", Dimension::time));
  EXPECT_FALSE(parse_quantity("deg", Dimension::angle));
  EXPECT_FALSE(parse_quantity("1,5", Dimension::plain));
}

}  // namespace
}  // namespace vsaopt::io
