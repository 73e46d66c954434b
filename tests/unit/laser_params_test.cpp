#include "pipeline/laser_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace skinlaser;

TEST(LaserParams, FluenceIsEnergyOverSpotArea) {
  LaserParams p{0.004, 0.6, 10};
  EXPECT_NEAR(p.spotArea(), M_PI * 0.004 * 0.004 / 4, 1e-18);
  // The paper's human-trial set: 600 mJ on a 4 mm spot is 4.77 J/cm2 (the paper states 10 J/cm2).
  EXPECT_NEAR(p.fluenceJPerCm2(), 4.7746, 1e-3);
  EXPECT_NEAR(p.maxToolSpeed(), 0.04, 1e-12);
}

TEST(LaserParams, ValidSetAccepted) {
  EXPECT_TRUE(validate({0.004, 0.6, 10}, LaserLimits{}).has_value());
  EXPECT_TRUE(validate({0.004, 0.6, 1}, LaserLimits{}).has_value());
}

TEST(LaserParams, RejectsEachBadValueWithItsName) {
  const LaserLimits lim;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    LaserParams p;
    const char* word;
  } cases[] = {
      {{nan, 0.6, 10}, "spot diameter"},     {{-0.004, 0.6, 10}, "spot diameter"},
      {{0.02, 0.6, 10}, "spot diameter"},    {{0.004, inf, 10}, "pulse energy"},
      {{0.004, -1, 10}, "pulse energy"},     {{0.004, 0.6, 0.5}, "repetition rate"},
      {{0.004, 0.6, 11}, "repetition rate"}, {{0.004, 0.6, nan}, "repetition rate"},
      {{0.002, 1.5, 5}, "fluence"},  // 47.7 J/cm2
  };
  for (const auto& c : cases) {
    auto r = validate(c.p, lim);
    ASSERT_FALSE(r.has_value()) << c.word;
    EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(r.error().message.find(c.word), std::string::npos) << r.error().message;
  }
}
