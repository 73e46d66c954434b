// Lasso and custom-region selection: points inside a polygon drawn on the screen, projected with the view
// it was drawn in; the same projection as the segmentation's K [R|t]; behind-the-eye and hidden points.
#include "pipeline/screen_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pipeline/face_regions.hpp"
#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

/// A camera 0.5 m above the origin looking down -z of the world (its y down the image).
Pose cameraAbove(double height) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  return makePose(R, {0, 0, height});
}

}  // namespace

TEST(ScreenSelection, MatchesThePinholeProjection) {
  CameraIntrinsics k;
  const Pose T_W_C = cameraAbove(0.5);
  const ScreenView view = screenViewFromCamera(k, T_W_C);
  const Pose T_C_W = T_W_C.inverse();
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, -0.05, 0.02), Eigen::Vector3d(-0.2, 0.13, -0.1)}) {
    const ScreenPoint s = projectToScreen(view, x);
    const Eigen::Vector2d expected = k.project(T_C_W * x);
    EXPECT_TRUE(s.inFront);
    EXPECT_LT((s.pixel - expected).norm(), 1e-9) << x.transpose();
    EXPECT_NEAR(s.depth, (T_C_W * x).z(), 1e-12);
  }
  EXPECT_FALSE(projectToScreen(view, {0, 0, 1.0}).inFront);  // behind the eye
}

TEST(ScreenSelection, SelectsThePointsInsideAConcavePolygon) {
  CameraIntrinsics k;
  const ScreenView view = screenViewFromCamera(k, cameraAbove(0.5));
  // An L-shaped lasso in pixels; the plane z = 0 sampled every 2 mm.
  const std::vector<Eigen::Vector2d> lasso = {{200, 100}, {440, 100}, {440, 200}, {300, 200}, {300, 380}, {200, 380}};
  std::vector<SurfacePoint> points;
  for (double x = -0.2; x <= 0.2; x += 0.002) {
    for (double y = -0.2; y <= 0.2; y += 0.002)
      points.push_back(test::surfacePoint({x, y, 0}, Eigen::Vector3d::UnitZ()));
  }
  auto mask = selectInPolygon(points, lasso, view);
  ASSERT_TRUE(mask) << mask.error().message;
  std::size_t selected = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d px = projectToScreen(view, points[i].x.cast<double>()).pixel;
    const bool inTop = px.x() > 200 && px.x() < 440 && px.y() > 100 && px.y() < 200;
    const bool inLeg = px.x() > 200 && px.x() < 300 && px.y() > 100 && px.y() < 380;
    if ((*mask)[i]) ++selected;
    EXPECT_EQ((*mask)[i] != 0, inTop || inLeg) << px.transpose();
  }
  // Area: (240 x 100 + 100 x 180) px at 0.5 m and f = 570 px -> 0.0323 m^2, 4 mm^2 per point.
  const double area = (240.0 * 100 + 100.0 * 180) * std::pow(0.5 / 570.0, 2);
  EXPECT_NEAR(static_cast<double>(selected), area / 4e-6, 0.03 * area / 4e-6);
}

TEST(ScreenSelection, VisibleOnlyLeavesOutWhatIsHidden) {
  CameraIntrinsics k;
  const ScreenView view = screenViewFromCamera(k, cameraAbove(0.5));
  std::vector<SurfacePoint> points;
  for (double x = -0.05; x <= 0.05; x += 0.001) {
    for (double y = -0.05; y <= 0.05; y += 0.001) {
      points.push_back(test::surfacePoint({x, y, 0.0}, Eigen::Vector3d::UnitZ()));    // front surface
      points.push_back(test::surfacePoint({x, y, -0.05}, Eigen::Vector3d::UnitZ()));  // 5 cm behind it
    }
  }
  const std::vector<Eigen::Vector2d> box = {{0, 0}, {640, 0}, {640, 480}, {0, 480}};
  auto all = selectInPolygon(points, box, view);
  ScreenSelectionParams visible;
  visible.visibleOnly = true;
  auto front = selectInPolygon(points, box, view, visible);
  ASSERT_TRUE(all && front);
  std::size_t nAll = 0, nFront = 0, hiddenSelected = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    nAll += (*all)[i];
    nFront += (*front)[i];
    if ((*front)[i] && points[i].x.z() < -0.01f) ++hiddenSelected;
  }
  EXPECT_EQ(nAll, points.size());
  EXPECT_EQ(hiddenSelected, 0u);
  EXPECT_EQ(nFront, points.size() / 2);
}

TEST(ScreenSelection, BadInputIsRefused) {
  const ScreenView view = screenViewFromCamera({}, cameraAbove(0.5));
  const std::vector<SurfacePoint> points = {test::surfacePoint({0, 0, 0}, Eigen::Vector3d::UnitZ())};
  EXPECT_FALSE(selectInPolygon(points, std::vector<Eigen::Vector2d>{{0, 0}, {10, 10}}, view));
  EXPECT_FALSE(selectInPolygon(points, std::vector<Eigen::Vector2d>{{0, 0}, {10, 0}, {20, 0}}, view));  // no area
  EXPECT_FALSE(selectInPolygon(points, std::vector<Eigen::Vector2d>{{0, 0}, {10, 0}, {NAN, 5}}, view));
  ScreenView broken = view;
  broken.width = 0;
  EXPECT_FALSE(selectInPolygon(points, std::vector<Eigen::Vector2d>{{0, 0}, {10, 0}, {5, 5}}, broken));
  std::vector<SurfacePoint> nan = points;
  nan[0].x.x() = NAN;  // never selected, never an error
  auto m = selectInPolygon(nan, std::vector<Eigen::Vector2d>{{0, 0}, {640, 0}, {320, 480}}, view);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)[0], 0);
}

// The banded test gives insidePolygon's answer, point for point: random free-hand-like loops (self-crossing
// ones too) and points on a pixel grid, at vertices' heights and on vertices.
TEST(PolygonBands, AgreesWithRayCastingEverywhere) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t tested = 0, inside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int corners = 3 + trial * 5;
    std::vector<Eigen::Vector2d> polygon;
    for (int i = 0; i < corners; ++i) {
      const double a = 2 * 3.14159265358979 * i / corners, r = 100 + 80 * u(rng);
      Eigen::Vector2d v(300 + r * std::cos(a), 200 + r * std::sin(a));
      if (trial % 4 == 3) v = {400 * u(rng), 400 * u(rng)};  // a tangle
      if (trial % 5 == 4) v = v.array().round();             // on pixel corners: equal heights
      polygon.push_back(v);
    }
    const PolygonBands bands(polygon);
    std::vector<Eigen::Vector2d> probes;
    for (double y = -5; y <= 405; y += 2.5)
      for (double x = -5; x <= 605; x += 2.5) probes.emplace_back(x, y);
    for (const Eigen::Vector2d& v : polygon) {
      probes.push_back(v);
      probes.emplace_back(v.x() - 0.5, v.y());
      probes.emplace_back(v.x() + 0.5, v.y());
    }
    probes.emplace_back(NAN, 100.0);
    probes.emplace_back(100.0, NAN);
    for (const Eigen::Vector2d& p : probes) {
      const bool expected = insidePolygon(polygon, p);
      ASSERT_EQ(bands.inside(p), expected) << "trial " << trial << " at " << p.transpose();
      inside += expected;
      ++tested;
    }
  }
  EXPECT_GT(inside, tested / 10);  // the probes were not all outside
}
