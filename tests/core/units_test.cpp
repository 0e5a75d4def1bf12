#include "nde5d/core/units.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "nde5d/core/error.hpp"

namespace nde5d::units {
namespace {

TEST(CoreUnits, LengthsConvertToMetres) {
  EXPECT_DOUBLE_EQ(parse_length("0.005", "f"), 0.005);
  EXPECT_DOUBLE_EQ(parse_length("5 mm", "f"), 0.005);
  EXPECT_DOUBLE_EQ(parse_length("5mm", "f"), 0.005);
  EXPECT_DOUBLE_EQ(parse_length(" 2 cm ", "f"), 0.02);
  EXPECT_DOUBLE_EQ(parse_length("1 in", "f"), 0.0254);
  EXPECT_DOUBLE_EQ(parse_length("-3 ft", "f"), -0.9144);
  EXPECT_DOUBLE_EQ(parse_length("1e-3 m", "f"), 1e-3);
  EXPECT_DOUBLE_EQ(length_scale("mm"), 1e-3);
}

TEST(CoreUnits, AnglesConvertToRadians) {
  EXPECT_DOUBLE_EQ(parse_angle("0.5", "a"), 0.5);
  EXPECT_DOUBLE_EQ(parse_angle("180 deg", "a"), std::numbers::pi);
  EXPECT_DOUBLE_EQ(parse_angle("1 rad", "a"), 1.0);
}

TEST(CoreUnits, DurationsConvertToSeconds) {
  EXPECT_DOUBLE_EQ(parse_duration("10", "t"), 10.0);
  EXPECT_DOUBLE_EQ(parse_duration("500 ms", "t"), 0.5);
  EXPECT_DOUBLE_EQ(parse_duration("2 min", "t"), 120.0);
  EXPECT_THROW(parse_duration("3 h", "t"), OptionError);
}

TEST(CoreUnits, SpeedsConvertToMetresPerSecond) {
  EXPECT_DOUBLE_EQ(parse_speed("0.05", "v"), 0.05);
  EXPECT_DOUBLE_EQ(parse_speed("50 mm/s", "v"), 0.05);
  EXPECT_DOUBLE_EQ(parse_speed("2 in/s", "v"), 0.0508);
  EXPECT_THROW(parse_speed("50 mm", "v"), OptionError);
  EXPECT_THROW(parse_speed("50 mm/min", "v"), OptionError);
  EXPECT_THROW(parse_speed("50 yd/s", "v"), OptionError);
}

TEST(CoreUnits, BadTextNamesTheField) {
  const auto message = [](auto f) -> std::string {
    try {
      f();
    } catch (const OptionError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message([] { parse_length("five", "plan.standoff"); }).rfind("plan.standoff:", 0), 0u);
  EXPECT_NE(message([] { parse_length("5 furlongs", "x"); }).find("furlongs"), std::string::npos);
  EXPECT_NE(message([] { parse_length("nan", "x"); }).find("finite"), std::string::npos);
  EXPECT_NE(message([] { parse_length("", "x"); }).find("number"), std::string::npos);
  EXPECT_NE(message([] { parse_angle("3 grad", "x"); }).find("grad"), std::string::npos);
  EXPECT_THROW(length_scale("parsec"), InputError);
}

}  // namespace
}  // namespace nde5d::units
