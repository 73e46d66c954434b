// The paper's S-path planner: strips one spot wide along the surface, the averaging kernel's mean
// positions and normals as path points, boustrophedon order, half a spot inside the boundary, last partial
// strip kept, holes stepped over, tilted surfaces.
#include "pipeline/paper_spath.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

/// A camera 0.5 m above the patch, looking down -z (image x along +x, image y along -y).
Pose cameraAbove() {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  return makePose(R, {0.0235, 0.0235, 0.5});
}

}  // namespace

TEST(PaperSPath, PapersPatchGivesTwelveStripsHalfASpotInside) {
  const test::Patch patch = test::flatPatch(0.047, 0.00025);
  PaperSPathParams params;
  params.T_B_C = cameraAbove();
  auto path = planPaperSPath(patch.points, params);
  ASSERT_TRUE(path) << path.error().message;
  EXPECT_TRUE(path->horizontal);
  // 11 full strips of 4 mm and the last partial one (3 mm), each with 11 full kernels and a partial one.
  ASSERT_EQ(path->strips.size(), 12u);
  for (std::size_t k = 0; k < path->strips.size(); ++k) {
    const auto& strip = path->strips[k];
    ASSERT_EQ(strip.size(), 12u) << k;
    EXPECT_NEAR(path->stripTilt[k], 0.0, 1e-6);
    // Strips run back and forth; rows 4 mm apart, the first half a spot inside (y from the camera's top).
    const double dir = strip.back().position.x() - strip.front().position.x();
    EXPECT_GT(k % 2 == 0 ? dir : -dir, 0.04) << k;
    // The bins start at the outermost samples, half a sample spacing (0.125 mm) inside the patch's edge.
    const double y = strip.front().position.y();
    if (k < 11) {
      EXPECT_NEAR(y, 0.047 - 0.002 - 0.004 * static_cast<double>(k), 1.3e-4) << k;
    }
    const auto& first = k % 2 == 0 ? strip.front() : strip.back();
    EXPECT_NEAR(first.position.x(), 0.002, 1.3e-4) << k;
    for (const PathPoint& p : strip) EXPECT_NEAR(p.normal.z(), 1.0, 1e-9);
  }
  EXPECT_NEAR(path->strips.back().front().position.y(), 0.0015, 1.3e-4);  // the partial strip's centre
  EXPECT_EQ(path->skippedKernels, 0u);
}

TEST(PaperSPath, TiltedSurfaceKeepsStripsOneSpotApartAlongIt) {
  // The patch turned by 40 degrees about x: its strips span 4 mm * cos(40 deg) in the image.
  const double tilt = 40 * std::numbers::pi / 180;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<SurfacePoint> points;
  for (const SurfacePoint& p : test::flatPatch(0.047, 0.00025).points) {
    points.push_back(test::surfacePoint(R * p.x.cast<double>(), R * Eigen::Vector3d::UnitZ()));
  }
  PaperSPathParams params;
  params.T_B_C = cameraAbove();
  auto path = planPaperSPath(points, params);
  ASSERT_TRUE(path) << path.error().message;
  ASSERT_GE(path->strips.size(), 11u);
  for (std::size_t k = 0; k + 1 < path->strips.size() - 1; ++k) {  // full strips
    EXPECT_NEAR(path->stripTilt[k], tilt, 1e-3) << k;
    const Eigen::Vector3d a = path->strips[k].front().position, b = path->strips[k + 1].back().position;
    EXPECT_NEAR((b - a).dot(R * Eigen::Vector3d::UnitY()), -0.004, 2e-4) << k;  // along the surface
  }
}

TEST(PaperSPath, AHoleIsSteppedOverAndTheStripGoesOn) {
  std::vector<SurfacePoint> points;
  for (const SurfacePoint& p : test::flatPatch(0.047, 0.00025).points) {
    const double dx = p.x.x() - 0.0235, dy = p.x.y() - 0.0235;
    if (std::hypot(dx, dy) > 0.008) points.push_back(p);  // a hole of 16 mm
  }
  PaperSPathParams params;
  params.T_B_C = cameraAbove();
  auto path = planPaperSPath(points, params);
  ASSERT_TRUE(path);
  ASSERT_EQ(path->strips.size(), 12u);
  EXPECT_GT(path->skippedKernels, 0u);
  for (const auto& strip : path->strips) {
    bool left = false, right = false;
    for (const PathPoint& p : strip) {
      left = left || p.position.x() < 0.01;
      right = right || p.position.x() > 0.037;
      EXPECT_GT(std::hypot(p.position.x() - 0.0235, p.position.y() - 0.0235), 0.008 - 1e-3) << "over the hole";
    }
    EXPECT_TRUE(left && right) << "a strip stopped at the hole";
  }
}

TEST(PaperSPath, TallRegionsGetVerticalPathsAndBadInputIsRefused) {
  std::vector<SurfacePoint> nose;
  for (double x = 0; x < 0.015; x += 0.00025) {
    for (double y = 0; y < 0.04; y += 0.00025) nose.push_back(test::surfacePoint({x, y, 0}, Eigen::Vector3d::UnitZ()));
  }
  PaperSPathParams params;
  params.T_B_C = cameraAbove();
  auto path = planPaperSPath(nose, params);
  ASSERT_TRUE(path);
  EXPECT_FALSE(path->horizontal);
  EXPECT_EQ(path->strips.size(), 4u);  // 3 full strips of 4 mm and a 3 mm one across 15 mm
  EXPECT_FALSE(planPaperSPath({}, params));
  std::vector<SurfacePoint> bad = nose;
  bad[3].n = Eigen::Vector3f::Zero();
  auto e = planPaperSPath(bad, params);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("normal"), std::string::npos);
  PaperSPathParams zero = params;
  zero.spotDiameter = 0;
  EXPECT_FALSE(planPaperSPath(nose, zero));
  EXPECT_FALSE(planPaperSPath(test::flatPatch(0.003, 0.00025).points, params));  // smaller than a spot
}
