// The plan preview's geometry (render/plan_markers.hpp): shot disks, the path ribbon, the tool cone.
#include "render/plan_markers.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "render/region_colours.hpp"

namespace skinlaser::render {
namespace {

TEST(PlanMarkers, DisksLieOnTheSkinWithTheSpotsDiameter) {
  std::vector<ShotMarker> shots(3);
  shots[0].position = {0, 0, 0};
  shots[0].normal = {0, 0, 1};
  shots[1].position = {0.01f, 0, 0};
  shots[1].normal = Eigen::Vector3f(1, 0, 1).normalized();
  shots[2].position = {0.02f, 0.0f, 0.0f};
  shots[2].normal = {0, 0, -3};  // not unit: normalised
  shots[2].colour = {255, 0, 0};
  PlanMarkerStyle style;
  style.diskSegments = 16;
  TriangleMesh mesh;
  appendShotDisks(mesh, shots, 0.004f, style);
  ASSERT_EQ(mesh.vertices.size(), 3u * 17u);
  ASSERT_EQ(mesh.triangles.size(), 3u * 16u);
  ASSERT_TRUE(mesh.hasNormals());
  ASSERT_TRUE(mesh.hasColors());
  for (std::size_t s = 0; s < 3; ++s) {
    const Eigen::Vector3f n = shots[s].normal.normalized();
    const Eigen::Vector3f centre = mesh.vertices[s * 17];
    EXPECT_NEAR((centre - shots[s].position).dot(n), style.lift, 1e-7f);
    for (std::size_t k = 1; k < 17; ++k) {
      const Eigen::Vector3f r = mesh.vertices[s * 17 + k] - centre;
      EXPECT_NEAR(r.norm(), 0.002f, 1e-6f);
      EXPECT_NEAR(r.dot(n), 0.0f, 1e-6f);
      EXPECT_EQ(mesh.colors[s * 17 + k], shots[s].colour);
    }
  }
  // Each triangle faces along its shot's normal.
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    EXPECT_GT((b - a).cross(c - a).dot(mesh.normals[t[0]]), 0.0f);
  }
}

TEST(PlanMarkers, ARibbonJoinsConsecutiveShotsAndSkipsNonFiniteOnes) {
  std::vector<ShotMarker> shots(4);
  shots[0].position = {0, 0, 0};
  shots[1].position = {0.004f, 0, 0};
  shots[2].position = {0.004f, std::numeric_limits<float>::quiet_NaN(), 0};
  shots[3].position = {0.008f, 0, 0};
  PlanMarkerStyle style;
  TriangleMesh mesh;
  appendPathRibbon(mesh, shots, style);
  ASSERT_EQ(mesh.triangles.size(), 2u);  // only 0 -> 1: the segments touching the NaN shot are dropped
  ASSERT_EQ(mesh.vertices.size(), 4u);
  // Across the path (y) the ribbon is ribbonWidth wide; it floats above the disks.
  EXPECT_NEAR(std::abs(mesh.vertices[1].y() - mesh.vertices[0].y()), style.ribbonWidth, 1e-7f);
  for (const auto& v : mesh.vertices) EXPECT_NEAR(v.z(), 2 * style.lift, 1e-7f);
  TriangleMesh disks;
  appendShotDisks(disks, shots, 0.004f);
  EXPECT_EQ(disks.vertices.size(), 3u * 17u);  // the NaN shot has no disk
}

TEST(PlanMarkers, EachTofRayRunsToTheSkinInTheColourOfItsZone) {
  const SafetyConfig safety;
  std::array<TofRay, 3> rays;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  rays[0] = {Eigen::Vector3d(0, 0, 0.2), down, 0.125};                                         // operation
  rays[1] = {Eigen::Vector3d(0.03, 0, 0.2), down, std::numeric_limits<double>::infinity()};    // nothing in range
  rays[2] = {Eigen::Vector3d(-0.03, 0, 0.2), down, std::numeric_limits<double>::quiet_NaN()};  // unknown
  TriangleMesh mesh;
  appendTofRays(mesh, rays, safety, 0.3f, 0.0006f, 6);
  ASSERT_EQ(mesh.vertices.size(), 3u * 12u);
  ASSERT_EQ(mesh.triangles.size(), 3u * 12u);
  ASSERT_EQ(mesh.colors.size(), mesh.vertices.size());
  const float expectedLength[3] = {0.125f, 0.3f, 0.02f};
  const Rgb expectedColour[3] = {zoneColour(SafetyZone::Operation), zoneColour(SafetyZone::Free),
                                 zoneColour(SafetyZone::Danger)};
  for (std::size_t r = 0; r < 3; ++r) {
    float lowest = 1.0f, highest = -1.0f;
    for (std::size_t k = 12 * r; k < 12 * (r + 1); ++k) {
      const Eigen::Vector3f& v = mesh.vertices[k];
      EXPECT_NEAR(std::hypot(v.x() - float(rays[r].origin.x()), v.y()), 0.0006f, 1e-6f);  // on the prism
      lowest = std::min(lowest, v.z());
      highest = std::max(highest, v.z());
      EXPECT_EQ(mesh.colors[k], expectedColour[r]) << "ray " << r;
    }
    EXPECT_NEAR(highest, 0.2f, 1e-6f);
    EXPECT_NEAR(highest - lowest, expectedLength[r], 1e-6f) << "ray " << r;
  }
  EXPECT_NE(zoneColour(SafetyZone::Operation), zoneColour(SafetyZone::Near));
}

TEST(PlanMarkers, TheToolConeStandsOnTheNormalWithItsTipAtTheFocalPoint) {
  TriangleMesh mesh;
  const Eigen::Vector3f tip(0.1f, 0.2f, 0.3f), axis = Eigen::Vector3f(0, 1, 1).normalized();
  appendToolCone(mesh, tip, axis, 0.06f, 0.008f, {1, 2, 3}, 12);
  ASSERT_EQ(mesh.vertices.size(), 2u + 12u);
  ASSERT_EQ(mesh.triangles.size(), 24u);
  EXPECT_TRUE(mesh.vertices[0].isApprox(tip));
  EXPECT_TRUE(mesh.vertices[1].isApprox(tip + 0.06f * axis));
  for (std::size_t k = 2; k < mesh.vertices.size(); ++k) {
    const Eigen::Vector3f r = mesh.vertices[k] - mesh.vertices[1];
    EXPECT_NEAR(r.norm(), 0.008f, 1e-6f);
    EXPECT_NEAR(r.dot(axis), 0.0f, 1e-6f);
  }
}

TEST(RegionColours, SelectedRegionsTakeTheirColourOthersKeepTheSkinsWithATint) {
  Cloud cloud;
  for (int i = 0; i < 3; ++i)
    cloud.points.push_back({Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), {200, 100, 50}});
  cloud.hasColors = true;
  const std::vector<FaceRegion> labels = {FaceRegion::Nose, FaceRegion::Forehead, FaceRegion::None};
  std::array<bool, 8> selected{};
  selected[static_cast<std::size_t>(FaceRegion::Nose)] = true;
  colourByRegion(cloud, labels, selected);
  EXPECT_EQ(cloud.points[0].c, regionColour(FaceRegion::Nose));
  const Rgb forehead = regionColour(FaceRegion::Forehead);
  for (std::size_t j = 0; j < 3; ++j) {
    const Rgb skin{200, 100, 50};
    EXPECT_NEAR(cloud.points[1].c[j], 0.2 * forehead[j] + 0.8 * skin[j], 1.0);
  }
  EXPECT_EQ(cloud.points[2].c, (Rgb{110, 55, 27}));
  EXPECT_NE(regionColour(FaceRegion::LeftCheek), regionColour(FaceRegion::RightCheek));
}

TEST(PlanPreview, ShotsArePlannedVisitedOrUnreachableInTheirOwnColours) {
  ShotPlan plan;
  for (int r = 0; r < 2; ++r) {
    RegionPlan region;
    region.region = r == 0 ? FaceRegion::Nose : FaceRegion::UpperLip;
    for (int k = 0; k < 3; ++k) {
      PlannedShot shot;
      shot.position = Eigen::Vector3d(0.004 * k, 0.01 * r, 0);
      shot.normal = Eigen::Vector3d::UnitZ();
      if (!(r == 1 && k == 0)) shot.joints = Joints{};  // the second region's first shot is unreachable
      region.shots.push_back(shot);
    }
    plan.regions.push_back(region);
  }
  EXPECT_EQ(shotCount(plan, false), 6u);
  EXPECT_EQ(shotCount(plan, true), 5u);
  EXPECT_EQ(shotAt(plan, 4), &plan.regions[1].shots[1]);
  EXPECT_EQ(shotAt(plan, 6), nullptr);
  EXPECT_EQ(indexOfReachable(plan, 4), 4u) << "the second region's first shot is skipped";
  EXPECT_EQ(indexOfReachable(plan, 3), 2u);
  EXPECT_FALSE(indexOfReachable(plan, 0));
  EXPECT_FALSE(indexOfReachable(plan, 6));
  // Four reachable shots visited: the first region's three and the second region's second.
  const TriangleMesh mesh = planPreviewMesh(plan, 0.004, 4, std::nullopt);
  ASSERT_TRUE(mesh.hasColors());
  std::vector<Rgb> centres;
  // Disks come region by region, 17 vertices each (centre first), then the region's ribbon (4 per segment).
  std::size_t v = 0;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 3; ++k, v += 17) centres.push_back(mesh.colors[v]);
    v += 2 * 4;
  }
  ASSERT_EQ(v, mesh.vertices.size());
  const Rgb planned = {120, 230, 255}, visited = {255, 150, 40}, unreachable = {255, 40, 40};
  EXPECT_EQ(centres[0], visited);
  EXPECT_EQ(centres[2], visited);
  EXPECT_EQ(centres[3], unreachable);
  EXPECT_EQ(centres[4], visited);
  EXPECT_EQ(centres[5], planned);
  // The tool at shot 4 (plan order) adds its cone: 2 + 24 vertices.
  const TriangleMesh withTool = planPreviewMesh(plan, 0.004, 0, 4);
  EXPECT_EQ(withTool.vertices.size(), mesh.vertices.size() + 26u);
}

}  // namespace
}  // namespace skinlaser::render
