#include "pipeline/cloud.hpp"

#include <gtest/gtest.h>

#include <limits>

using namespace skinlaser;

TEST(Cloud, RemoveNonFiniteKeepsLabelsAligned) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 6; ++i) {
    SurfacePoint p;
    p.x = i % 2 ? Eigen::Vector3f(nan, 0, 0) : Eigen::Vector3f(float(i), 0, 0);
    c.points.push_back(p);
    c.labels.push_back(i);
  }
  c.width = 3;
  c.height = 2;
  EXPECT_TRUE(c.isOrganized());
  EXPECT_EQ(countFinite(c), 3u);
  const Cloud f = removeNonFinite(c);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_FALSE(f.isOrganized());
  EXPECT_EQ(f.labels, (std::vector<std::int32_t>{0, 2, 4}));
  Eigen::Vector3f lo, hi;
  ASSERT_TRUE(bounds(c, lo, hi));
  EXPECT_EQ(lo.x(), 0);
  EXPECT_EQ(hi.x(), 4);
  Cloud empty;
  EXPECT_FALSE(bounds(empty, lo, hi));
}
