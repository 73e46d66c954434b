// The tool's safety zone from its TOF readings, and the readings its sensors would give over a cloud.
#include "pipeline/safety_zone.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "pipeline/plan_json.hpp"
#include "pipeline/shot_zones.hpp"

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

/// A cap of a sphere (radius 90 mm, centre 0.25 m along z, the part facing the origin) sampled at random,
/// with a few non-finite points among them.
std::vector<SurfacePoint> randomCap(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SurfacePoint> points;
  for (int k = 0; k < 20000; ++k) {
    const double z = -u(rng), phi = 2 * M_PI * u(rng), rho = std::sqrt(1 - z * z);
    SurfacePoint p;
    p.x = (Eigen::Vector3d(0, 0, 0.25) + 0.09 * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z))
              .cast<float>();
    points.push_back(p);
    if (k % 5000 == 0) {
      SurfacePoint nan;
      nan.x = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
      points.push_back(nan);
    }
  }
  return points;
}

bool sameReading(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

TEST(SafetyZone, TheCasterForManyPosesReadsWhatEachSingleCastReads) {
  const EndEffectorConfig tool;
  const std::vector<SurfacePoint> cap = randomCap(7);
  const TofRayCaster caster(cap);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t hits = 0, misses = 0, tooNear = 0;
  for (int k = 0; k < 400; ++k) {
    // Poses around the cap: the beam roughly at the sphere, some rays past its rim, some from too near.
    Pose T_B_E = Pose::Identity();
    T_B_E.linear() = Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() +
                                                         Eigen::Vector3d(1e-3, 0, 0))
                         .toRotationMatrix();
    T_B_E.translation() = Eigen::Vector3d(0.08 * u(rng), 0.08 * u(rng), 0.05 * u(rng) + (k % 10 == 0 ? 0.09 : 0.0));
    const auto single = castTofRays(T_B_E, tool.tof, cap);
    const auto many = caster.cast(T_B_E, tool.tof);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_TRUE(sameReading(single[i].reading, many[i].reading))
          << "pose " << k << " sensor " << i << ": " << single[i].reading << " vs " << many[i].reading;
      EXPECT_NEAR((single[i].origin - many[i].origin).norm(), 0.0, 1e-15);
      EXPECT_NEAR((single[i].direction - many[i].direction).norm(), 0.0, 1e-15);
      hits += std::isfinite(single[i].reading);
      misses += std::isinf(single[i].reading);
      tooNear += std::isnan(single[i].reading);
    }
  }
  // The poses exercise every kind of reading.
  EXPECT_GT(hits, 300u);
  EXPECT_GT(misses, 20u);
  EXPECT_GT(tooNear, 5u);
  std::cout << hits << " readings, " << misses << " with nothing in range, " << tooNear << " too near\n";
  // An empty cloud: nothing in range.
  const std::vector<SurfacePoint> none;
  const auto empty = TofRayCaster(none).cast(Pose::Identity(), tool.tof);
  for (const TofRay& ray : empty) EXPECT_TRUE(std::isinf(ray.reading));
}

TEST(SafetyZone, EveryReachableShotOfAPlanGetsItsZoneAndItSurvivesPlanJson) {
  const EndEffectorConfig tool;
  const SafetyConfig safety;
  const std::vector<SurfacePoint> skin = flatSkin(0.175);
  ShotPlan plan;
  RegionPlan r;
  r.region = FaceRegion::Forehead;
  r.name = "forehead";
  const auto shotAt = [](const Eigen::Vector3d& flange, bool reachable) {
    PlannedShot s;
    s.position = flange + Eigen::Vector3d(0, 0, 0.175);
    s.normal = -Eigen::Vector3d::UnitZ();
    s.pose.T_B_E = Pose::Identity();
    s.pose.T_B_E.translation() = flange;
    if (reachable) s.joints = Joints{};
    return s;
  };
  r.shots.push_back(shotAt({0, 0, 0}, true));         // sensors 125 mm from the skin: operation
  r.shots.push_back(shotAt({0, 0, -0.05}, true));     // 50 mm further out: near, no firing
  r.shots.push_back(shotAt({0.3, 0, 0}, true));       // beyond the skin's edge: nothing seen, free
  r.shots.push_back(shotAt({0, 0.02, 0.03}, false));  // out of reach: no zone
  plan.regions.push_back(r);
  annotateShotZones(plan, skin, tool.tof, safety);
  const std::vector<PlannedShot>& shots = plan.regions[0].shots;
  ASSERT_TRUE(shots[0].tofZone && shots[1].tofZone && shots[2].tofZone);
  EXPECT_EQ(*shots[0].tofZone, SafetyZone::Operation);
  EXPECT_EQ(*shots[1].tofZone, SafetyZone::Near);
  EXPECT_EQ(*shots[2].tofZone, SafetyZone::Free);
  EXPECT_FALSE(shots[3].tofZone);
  EXPECT_EQ(plan.regions[0].outsideOperationZone, 2u);
  EXPECT_EQ(shotsOutsideOperationZone(plan), 2u);

  const std::string path = (std::filesystem::temp_directory_path() / "skinlaser_tof_zone_plan.json").string();
  ASSERT_TRUE(writePlanJson(path, plan, PlanJsonInfo{}));
  auto back = readPlanJson(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(back) << back.error().message;
  const std::vector<PlannedShot>& read = back->plan.regions.at(0).shots;
  ASSERT_EQ(read.size(), 4u);
  EXPECT_EQ(read[1].tofZone, SafetyZone::Near);
  EXPECT_FALSE(read[3].tofZone);
  EXPECT_EQ(back->plan.regions[0].outsideOperationZone, 2u);
}

TEST(SafetyZone, APlanWhoseShotHasAFieldOfTheWrongTypeIsRefusedNamingTheShot) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "nose";
  for (int i = 0; i < 3; ++i) {
    PlannedShot s;
    s.position = Eigen::Vector3d(0.001 * i, 0, 0.175);
    s.normal = -Eigen::Vector3d::UnitZ();
    s.beamRoll = 0.1 * i;
    r.shots.push_back(s);
  }
  plan.regions.push_back(r);
  PlanJsonInfo info;
  info.spotDiameter = 0.004;
  nlohmann::json j = nlohmann::json::parse(planToJson(plan, info));
  const std::string path = (std::filesystem::temp_directory_path() / "skinlaser_wrong_type_plan.json").string();
  auto readBack = [&](const nlohmann::json& text) {
    std::ofstream(path) << text.dump();
    auto back = readPlanJson(path);
    std::filesystem::remove(path);
    return back;
  };
  auto good = readBack(j);
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_DOUBLE_EQ(good->plan.regions[0].shots[2].beamRoll, 0.2);
  j["regions"][0]["shots"][1]["beam_roll"] = "0.1";
  auto bad = readBack(j);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::FileCorrupt);
  EXPECT_NE(bad.error().message.find("region 'nose' shot 2"), std::string::npos) << bad.error().message;
  // The same at a region's or the plan's own fields.
  j["regions"][0]["shots"][1]["beam_roll"] = 0.1;
  j["regions"][0]["rolled"] = "two";
  bad = readBack(j);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::FileCorrupt);
  EXPECT_NE(bad.error().message.find(path), std::string::npos) << bad.error().message;
  j["regions"][0]["rolled"] = 2;
  j["repetition_rate"] = "fast";
  bad = readBack(j);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::FileCorrupt);
}

TEST(SafetyZone, NamesReadBackAsTheirZoneAndNothingElseDoes) {
  for (const SafetyZone z : {SafetyZone::Free, SafetyZone::Near, SafetyZone::Operation, SafetyZone::Danger}) {
    EXPECT_EQ(parseSafetyZone(toString(z)), z) << toString(z);
  }
  EXPECT_FALSE(parseSafetyZone("Operation"));  // the spelling is exact
  EXPECT_FALSE(parseSafetyZone(""));
  EXPECT_FALSE(parseSafetyZone("safe"));
}

}  // namespace
}  // namespace skinlaser
