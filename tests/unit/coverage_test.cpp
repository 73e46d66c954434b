// Coverage of a region by shot disks: the paper's flat 47 x 47 mm patch with a 4 mm spot on the square
// and the hexagonal lattice, the analytic overlap of two disks, surface (not projected) area on a curved
// region, disks kept to their side of a thin feature, and bad inputs.
#include "pipeline/coverage.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

constexpr double kPi = std::numbers::pi;

using test::flatPatch;
using test::Patch;

SurfacePoint point(double x, double y, double z, Eigen::Vector3f n = Eigen::Vector3f::UnitZ()) {
  return test::surfacePoint({x, y, z}, n.cast<double>());
}

ShotDisk shot(double x, double y, double z = 0.0, Eigen::Vector3d n = Eigen::Vector3d::UnitZ()) {
  return {Eigen::Vector3d(x, y, z), n};
}

}  // namespace

TEST(Coverage, PapersPatchWithTheSquareLatticeCovers68Percent) {
  const double side = 0.047, spot = 0.004;
  const Patch patch = flatPatch(side, 0.0001);
  std::vector<ShotDisk> shots;
  const double margin = (side - 11 * spot) / 2 + spot / 2;
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 11; ++j) shots.push_back(shot(margin + i * spot, margin + j * spot));
  }
  auto r = evaluateCoverage(patch.points, shots, {spot}, patch.areas);
  ASSERT_TRUE(r) << r.error().message;
  const double expected = 121 * kPi * 0.002 * 0.002 / (side * side);  // 0.6878
  EXPECT_NEAR(r->coveredFraction, expected, 0.005);                   // grid-sampled disk edges
  EXPECT_DOUBLE_EQ(r->overlapFraction, 0.0);
  EXPECT_NEAR(r->area, side * side, 1e-9);
  // The farthest point is a patch corner: sqrt(2) * 3.5 mm from the first centre, minus the radius.
  EXPECT_NEAR(r->largestGap, std::sqrt(2.0) * 0.0035 - 0.002, 1.5e-4);
  EXPECT_EQ(r->shots, 121u);
}

TEST(Coverage, PapersPatchWithTheHexagonalLatticeCovers81Percent) {
  const double side = 0.047, spot = 0.004, pitch = spot * std::sqrt(3.0) / 2;
  const Patch patch = flatPatch(side, 0.0001);
  std::vector<ShotDisk> shots;
  for (int row = 0;; ++row) {
    const double y = spot / 2 + row * pitch;
    if (y > side - spot / 2 + 1e-12) break;
    const double x0 = spot / 2 + (row % 2 ? spot / 2 : 0.0);
    for (double x = x0; x <= side - spot / 2 + 1e-12; x += spot) shots.push_back(shot(x, y));
  }
  ASSERT_EQ(shots.size(), 143u);  // 13 rows of 11
  auto r = evaluateCoverage(patch.points, shots, {spot}, patch.areas);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->coveredFraction, 143 * kPi * 0.002 * 0.002 / (side * side), 0.005);  // 0.8133
  EXPECT_GE(r->coveredFraction, 0.81);
  EXPECT_LT(r->overlapFraction, 1e-4);  // touching disks: only sampling at the contact points
}

TEST(Coverage, TwoOverlappingDisksGiveTheLensArea) {
  const double spot = 0.004, r = spot / 2, d = 0.002, side = 0.02;
  Patch patch = flatPatch(side, 0.00005);
  const std::vector<ShotDisk> shots = {shot(0.009, 0.01), shot(0.009 + d, 0.01)};
  auto c = evaluateCoverage(patch.points, shots, {spot}, patch.areas);
  ASSERT_TRUE(c) << c.error().message;
  const double lens = 2 * r * r * std::acos(d / (2 * r)) - (d / 2) * std::sqrt(4 * r * r - d * d);
  EXPECT_NEAR(c->overlapFraction * side * side, lens, 0.02 * lens);
  EXPECT_NEAR(c->coveredFraction * side * side, 2 * kPi * r * r - lens, 0.01 * (2 * kPi * r * r - lens));
}

TEST(Coverage, CurvedRegionCountsItsSurfaceAreaNotItsProjection) {
  // Upper half of a cylinder, radius 10 mm, 20 mm long, sampled uniformly at random over its area.
  const double R = 0.01, L = 0.02;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, kPi), along(0.0, L);
  std::vector<SurfacePoint> region;
  for (int i = 0; i < 60000; ++i) {
    const double a = angle(rng), y = along(rng);
    const Eigen::Vector3f n(static_cast<float>(std::cos(a)), 0.0f, static_cast<float>(std::sin(a)));
    region.push_back(point(R * std::cos(a), y, R * std::sin(a), n));
  }
  // One shot on top: it covers about pi r^2 of the surface.
  const std::vector<ShotDisk> shots = {shot(0.0, L / 2, R)};
  auto c = evaluateCoverage(region, shots, {0.004});
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_NEAR(c->area, kPi * R * L, 0.05 * kPi * R * L);  // 628 mm^2; the projection would be 400 mm^2
  const double disk = kPi * 0.002 * 0.002;
  EXPECT_NEAR(c->coveredFraction * c->area, disk, 0.1 * disk);
}

TEST(Coverage, ShotsAtTheSamplingsDenseSpotsAreCreditedOnlyWithTheirDisks) {
  // The paper's patch sampled at random, 1.2 points per mm^2 (some 15 under a disk), each point standing for
  // its share of the area. The shots sit where the points are dense, as the s-path's kernel means do: on a
  // 5.5 mm square lattice, each moved to the mean of the points within a radius of its site. The disks lie
  // inside the patch and apart, so they cover exactly their own area.
  const double side = 0.047, spot = 0.004, r = spot / 2, pitch = 0.0055;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, side);
  const auto n = static_cast<std::size_t>(1.2e6 * side * side);
  std::vector<SurfacePoint> region;
  for (std::size_t i = 0; i < n; ++i) region.push_back(point(u(rng), u(rng), 0.0));
  const std::vector<double> areas(n, side * side / static_cast<double>(n));
  std::vector<ShotDisk> shots;
  for (double x = r + 0.0015; x <= side - r - 0.0015; x += pitch) {
    for (double y = r + 0.0015; y <= side - r - 0.0015; y += pitch) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      int k = 0;
      for (const SurfacePoint& p : region) {
        if (std::hypot(p.x.x() - x, p.x.y() - y) <= r) {
          mean += p.x.cast<double>();
          ++k;
        }
      }
      ASSERT_GT(k, 0);
      shots.push_back(shot(mean.x() / k, mean.y() / k));
    }
  }
  for (std::size_t i = 0; i < shots.size(); ++i) {
    const Eigen::Vector3d& c = shots[i].position;
    ASSERT_TRUE(c.x() >= r && c.y() >= r && c.x() <= side - r && c.y() <= side - r);
    for (std::size_t j = 0; j < i; ++j) ASSERT_GE((shots[j].position - c).norm(), spot);
  }
  const double truth = static_cast<double>(shots.size()) * kPi * r * r / (side * side);
  // Counting the points inside the disks credits them with more: the setup is one that misleads it.
  std::size_t inside = 0;
  for (const SurfacePoint& p : region) {
    for (const ShotDisk& s : shots) {
      if (std::hypot(p.x.x() - s.position.x(), p.x.y() - s.position.y()) <= r) {
        ++inside;
        break;
      }
    }
  }
  const double counted = static_cast<double>(inside) / static_cast<double>(n);
  EXPECT_GT(counted, 1.02 * truth);
  auto c = evaluateCoverage(region, shots, {spot}, areas);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_NEAR(c->coveredFraction, truth, 0.002 * truth);
  EXPECT_EQ(c->overlapFraction, 0.0);
  std::cout << shots.size() << " disks: covered " << c->coveredFraction << " (their area " << truth
            << ", points inside them " << counted << ")\n";
}

TEST(Coverage, ADiskStaysOnItsSideOfAThinFeature) {
  // Two sheets 1 mm apart facing away from each other (like the two sides of a nostril's wall).
  std::vector<SurfacePoint> region;
  std::vector<double> areas;
  const double step = 0.0001;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) {
      region.push_back(point(i * step, j * step, 0.0005, Eigen::Vector3f::UnitZ()));
      region.push_back(point(i * step, j * step, -0.0005, -Eigen::Vector3f::UnitZ()));
      areas.push_back(step * step);
      areas.push_back(step * step);
    }
  }
  const std::vector<ShotDisk> shots = {shot(0.005, 0.005, 0.0005)};
  auto c = evaluateCoverage(region, shots, {0.004}, areas);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_NEAR(c->coveredFraction * c->area, kPi * 0.002 * 0.002, 0.03 * kPi * 0.002 * 0.002);
}

TEST(Coverage, BadInputsAreRefusedWithAReason) {
  const Patch patch = flatPatch(0.01, 0.001);
  const std::vector<ShotDisk> shots = {shot(0.005, 0.005)};
  EXPECT_FALSE(evaluateCoverage({}, shots, {0.004}));
  EXPECT_FALSE(evaluateCoverage(patch.points, shots, {0.0}, patch.areas));
  EXPECT_FALSE(evaluateCoverage(patch.points, shots, {std::nan("")}, patch.areas));
  CoverageParams fewSamples{0.004};
  fewSamples.diskSamples = 4;
  EXPECT_FALSE(evaluateCoverage(patch.points, shots, fewSamples, patch.areas));
  std::vector<SurfacePoint> noNormal = patch.points;
  noNormal[3].n = Eigen::Vector3f::Zero();
  auto e = evaluateCoverage(noNormal, shots, {0.004}, patch.areas);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("normal"), std::string::npos) << e.error().message;
  std::vector<SurfacePoint> nanPoint = patch.points;
  nanPoint[5].x.x() = std::nanf("");
  EXPECT_FALSE(evaluateCoverage(nanPoint, shots, {0.004}, patch.areas));
  const std::vector<ShotDisk> badShot = {shot(std::nan(""), 0.0)};
  EXPECT_FALSE(evaluateCoverage(patch.points, badShot, {0.004}, patch.areas));
  EXPECT_FALSE(evaluateCoverage(patch.points, shots, {0.004}, std::vector<double>(3, 1e-6)));
  // No shots is a valid question: nothing covered, the gap unbounded.
  auto none = evaluateCoverage(patch.points, {}, {0.004}, patch.areas);
  ASSERT_TRUE(none);
  EXPECT_EQ(none->coveredFraction, 0.0);
  EXPECT_TRUE(std::isinf(none->largestGap));
}
