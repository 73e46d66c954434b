// The k-d tree's answers against a brute-force search over the same points.
#include "pipeline/point_index.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace skinlaser;

namespace {

std::vector<Eigen::Vector3d> randomPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<Eigen::Vector3d> out(n);
  for (Eigen::Vector3d& p : out) p = {u(rng), u(rng), u(rng)};
  return out;
}

/// The nearest point by brute force: index and squared distance.
std::pair<std::size_t, double> bruteNearest(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  std::pair<std::size_t, double> best{0, std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d2 = (pts[i] - q).squaredNorm();
    if (d2 < best.second) best = {i, d2};
  }
  return best;
}

}  // namespace

TEST(PointIndex, TheNearestPointWithinARadiusIsTheNearestOrNone) {
  const std::vector<Eigen::Vector3d> pts = randomPoints(2000, 7);
  const PointIndex index(pts);
  const std::vector<Eigen::Vector3d> queries = randomPoints(500, 11);
  std::size_t found = 0, none = 0;
  for (const Eigen::Vector3d& q : queries) {
    const auto [i, d2] = bruteNearest(pts, q);
    const auto nearest = index.nearestPoint(q);
    ASSERT_TRUE(nearest);
    EXPECT_EQ(nearest->index, i);
    EXPECT_NEAR(nearest->distance2, d2, 1e-15);
    // A radius just beyond the nearest finds it; one just short of it finds nothing.
    const double d = std::sqrt(d2);
    const auto within = index.nearestWithin(q, d * (1 + 1e-9));
    ASSERT_TRUE(within);
    EXPECT_EQ(within->index, i);
    EXPECT_NEAR(within->distance2, d2, 1e-15);
    EXPECT_FALSE(index.nearestWithin(q, d * (1 - 1e-9)));
    // A fixed radius: found exactly when the nearest lies nearer.
    const double r = 0.004;
    const auto fixed = index.nearestWithin(q, r);
    EXPECT_EQ(fixed.has_value(), d < r);
    if (fixed) {
      EXPECT_EQ(fixed->index, i);
      ++found;
    } else {
      ++none;
    }
  }
  // The fixed radius splits the queries (the test covers both answers).
  EXPECT_GT(found, 50u);
  EXPECT_GT(none, 50u);
}

TEST(PointIndex, NonFinitePointsAndQueriesAndAnEmptyIndexGiveNoAnswer) {
  std::vector<Eigen::Vector3d> pts = randomPoints(100, 3);
  pts[5] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const PointIndex index(pts);
  EXPECT_EQ(index.size(), 99u);
  // The query at the non-finite point's slot never answers with it.
  for (const Eigen::Vector3d& q : randomPoints(50, 5)) {
    const auto nb = index.nearestWithin(q, 1.0);
    ASSERT_TRUE(nb);
    EXPECT_NE(nb->index, 5u);
  }
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(index.nearestWithin(nan, 1.0));
  EXPECT_FALSE(index.nearestWithin(pts[0], 0.0));
  EXPECT_FALSE(index.nearestWithin(pts[0], -1.0));
  const PointIndex empty(std::span<const Eigen::Vector3d>{});
  EXPECT_FALSE(empty.nearestWithin(Eigen::Vector3d::Zero(), 1.0));
  EXPECT_FALSE(empty.nearestPoint(Eigen::Vector3d::Zero()));
}
