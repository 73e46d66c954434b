// The tool's safety zone from its TOF readings, and the readings its sensors would give over a cloud.
#include "pipeline/safety_zone.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace skinlaser {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SafetyZone, TheSmallestReadingDecidesAndAnUnknownOneIsDanger) {
  const SafetyConfig s;  // danger < 0.105, operation [0.11, 0.14], free > 0.30
  const auto zone = [&](std::vector<double> readings) { return classifyZone(readings, s); };
  EXPECT_EQ(zone({0.125, 0.13, 0.2}), SafetyZone::Operation);
  EXPECT_EQ(zone({0.11, 0.5, kInf}), SafetyZone::Operation);
  EXPECT_EQ(zone({0.14, 0.14, 0.14}), SafetyZone::Operation);
  EXPECT_EQ(zone({0.141, 0.5, 0.5}), SafetyZone::Near);
  EXPECT_EQ(zone({0.107, 0.125, 0.125}), SafetyZone::Near);  // between danger and operation: no firing
  EXPECT_EQ(zone({0.30, kInf, kInf}), SafetyZone::Near);
  EXPECT_EQ(zone({0.31, kInf, kInf}), SafetyZone::Free);
  EXPECT_EQ(zone({kInf, kInf, kInf}), SafetyZone::Free);  // nothing within range: free space
  EXPECT_EQ(zone({0.104, 0.125, 0.125}), SafetyZone::Danger);
  EXPECT_EQ(zone({0.125, kNaN, 0.125}), SafetyZone::Danger);
  EXPECT_EQ(zone({0.5, -0.01, 0.5}), SafetyZone::Danger);
  EXPECT_EQ(zone({}), SafetyZone::Danger);
  EXPECT_STREQ(toString(SafetyZone::Operation), "operation");
}

/// A flat 1 mm grid, 200 x 200 mm, in the plane z = `z` of B.
std::vector<SurfacePoint> flatSkin(double z) {
  std::vector<SurfacePoint> points;
  for (int i = -100; i <= 100; ++i)
    for (int j = -100; j <= 100; ++j) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(0.001f * float(i), 0.001f * float(j), float(z));
      p.n = -Eigen::Vector3f::UnitZ();
      points.push_back(p);
    }
  return points;
}

TEST(SafetyZone, TheSensorsReadTheirDistanceToTheSkinAlongTheirRays) {
  const EndEffectorConfig tool;  // sensors 50 mm along the beam, focal point at 175 mm
  const SafetyConfig safety;
  const std::vector<SurfacePoint> skin = flatSkin(0.175);
  // The focal point on the skin, beam square to it: each sensor reads 125 mm, the operation zone.
  auto rays = castTofRays(Pose::Identity(), tool.tof, skin);
  std::vector<double> readings;
  for (const TofRay& ray : rays) {
    EXPECT_NEAR(ray.reading, 0.125, 1e-6);
    readings.push_back(ray.reading);
  }
  EXPECT_EQ(classifyZone(readings, safety), SafetyZone::Operation);

  // Tilted 20 degrees about x and raised 10 mm: each ray meets the plane where the geometry says.
  Pose T_B_E = Pose::Identity();
  T_B_E.linear() = Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_B_E.translation() = Eigen::Vector3d(0.0, 0.0, -0.010);
  rays = castTofRays(T_B_E, tool.tof, skin);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d o = T_B_E * tool.tof[i].position, d = T_B_E.linear() * tool.tof[i].direction;
    const double expected = (0.175 - o.z()) / d.z();
    EXPECT_NEAR(rays[i].reading, expected, 0.001) << "sensor " << i;
    EXPECT_NEAR((rays[i].origin - o).norm(), 0.0, 1e-12);
  }
  EXPECT_GT(std::abs(rays[0].reading - rays[1].reading), 0.005);  // the tilt shows in the readings

  // Skin 30 mm from the sensors (under their shortest distance): unknown, danger. No skin: free space.
  rays = castTofRays(Pose::Identity(), tool.tof, flatSkin(0.08));
  EXPECT_TRUE(std::isnan(rays[0].reading));
  readings = {rays[0].reading, rays[1].reading, rays[2].reading};
  EXPECT_EQ(classifyZone(readings, safety), SafetyZone::Danger);
  rays = castTofRays(Pose::Identity(), tool.tof, {});
  readings = {rays[0].reading, rays[1].reading, rays[2].reading};
  EXPECT_TRUE(std::isinf(rays[2].reading));
  EXPECT_EQ(classifyZone(readings, safety), SafetyZone::Free);
}

TEST(SafetyZone, ANonFinitePointIsNotSkin) {
  const EndEffectorConfig tool;
  std::vector<SurfacePoint> skin = flatSkin(0.175);
  SurfacePoint nan;
  nan.x = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  skin.insert(skin.begin(), nan);
  const auto rays = castTofRays(Pose::Identity(), tool.tof, skin);
  for (const TofRay& ray : rays) EXPECT_NEAR(ray.reading, 0.125, 1e-6);
}

}  // namespace
}  // namespace skinlaser
