// rollShotsIntoOperationZone: where the paper's roll about the beam puts a TOF sensor on skin that stands
// proud of the shot (the ridge of the nose, seen from its side), the tool turns about its beam until every
// sensor reads the operation zone; the focus, the beam and the spot stay.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "pipeline/cell_config.hpp"
#include "pipeline/shot_zones.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// The flange pose every shot below is derived from: the reachability search's seed joints, clear of every
/// singularity, the beam (flange z) pointing away from the base.
Pose baseFlange() {
  return forwardKinematics({0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0});
}

/// A point of `T_B_E0`'s frame in B.
SurfacePoint skinPoint(const Pose& T_B_E0, double x, double y, double z) {
  SurfacePoint p;
  p.x = (T_B_E0 * Eigen::Vector3d(x, y, z)).cast<float>();
  p.n = (T_B_E0.linear() * -Eigen::Vector3d::UnitZ()).cast<float>();
  return p;
}

/// In the frame of `T_B_E0`: skin square to the beam at the focus (175 mm out), and a ridge 30 mm proud of
/// it, 16 mm wide, where sensor 0 (35 mm off the beam along y) looks at the paper's roll.
std::vector<SurfacePoint> skinWithARidge(const Pose& T_B_E0) {
  std::vector<SurfacePoint> points;
  for (int i = -100; i <= 100; ++i) {
    for (int j = -100; j <= 100; ++j) {
      const double x = 0.001 * i, y = 0.001 * j;
      const bool ridge = std::abs(x) <= 0.008 && y >= 0.02 && y <= 0.05;
      points.push_back(skinPoint(T_B_E0, x, y, ridge ? 0.145 : 0.175));
    }
  }
  return points;
}

/// A shot whose flange sits at (dx, dy, dz) in `T_B_E0`'s frame, beam along its z, at the paper's roll.
PlannedShot shotAt(const Pose& T_B_E0, const Pose& T_E_L, double dx, double dy, double dz) {
  PlannedShot s;
  s.pose.T_B_E = T_B_E0 * makePose(Eigen::Matrix3d::Identity(), {dx, dy, dz});
  s.pose.T_B_L = s.pose.T_B_E * T_E_L;
  s.pose.ur = toUrPose(s.pose.T_B_E);
  s.position = s.pose.T_B_L.translation();
  s.normal = -s.pose.T_B_L.linear().col(2);
  auto q = checkReachable(s.pose.T_B_E, {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0});
  if (q) s.joints = *q;
  return s;
}

/// The skin with its ridge, and shots over it.
class ShotRoll : public ::testing::Test {
 protected:
  PlannedShot shot(double dx, double dy, double dz) const { return shotAt(E0, tool.T_E_L, dx, dy, dz); }
  RegionPlan region(const std::string& name, std::vector<PlannedShot> shots) const {
    RegionPlan r;
    r.name = name;
    r.shots = std::move(shots);
    return r;
  }
  const EndEffectorConfig tool;
  const SafetyConfig safety;
  const Pose E0 = baseFlange();
  const std::vector<SurfacePoint> skin = skinWithARidge(E0);
};

TEST_F(ShotRoll, AShotWhoseSensorSeesARidgeTurnsAboutTheBeamUntilItReadsTheOperationZone) {
  ShotPlan plan;
  const RegionPlan nose = region("nose", {
                                             shot(0.0, 0.0, 0.0),     // sensor 0 on the ridge
                                             shot(0.0, 0.004, 0.0),   // still on it
                                             shot(0.0, -0.03, 0.0),   // clear of it at any roll
                                             shot(0.05, 0.0, -0.05),  // 50 mm too far out: no roll helps
                                         });
  const RegionPlan cheek = region("left_cheek", {shot(0.0, -0.03, 0.0)});
  plan.regions = {nose, cheek};
  for (const RegionPlan& r : plan.regions)
    for (const PlannedShot& s : r.shots) ASSERT_TRUE(s.joints);

  // At the paper's roll the first two shots could not fire.
  ShotPlan paper = plan;
  annotateShotZones(paper, skin, tool.tof, safety);
  EXPECT_EQ(paper.regions[0].shots[0].tofZone, SafetyZone::Danger);
  EXPECT_EQ(paper.regions[0].shots[1].tofZone, SafetyZone::Danger);
  EXPECT_EQ(paper.regions[0].shots[2].tofZone, SafetyZone::Operation);
  EXPECT_EQ(paper.regions[0].outsideOperationZone, 3u);
  EXPECT_EQ(paper.regions[0].rolled, 0u);

  rollShotsIntoOperationZone(plan, skin, tool.tof, safety);
  const std::vector<PlannedShot>& shots = plan.regions[0].shots;
  // Sensor 0 leaves the 16 mm ridge (and its 2 mm beam radius) at 20 degrees, the nearest roll that does
  // (10 degrees still sees it); the next shots keep that roll while the zone allows it.
  for (std::size_t i = 0; i < 3; ++i) {
    const PlannedShot& s = shots[i];
    const PlannedShot& before = nose.shots[i];
    EXPECT_EQ(s.tofZone, SafetyZone::Operation) << "shot " << i;
    EXPECT_NEAR(std::abs(s.beamRoll), 20 * kDeg, 1e-9) << "shot " << i;
    // The focus and the beam where they were; the flange turned about the beam by the roll.
    EXPECT_NEAR((s.pose.T_B_L.translation() - before.pose.T_B_L.translation()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((s.pose.T_B_E * tool.T_E_L).translation().x(), s.pose.T_B_L.translation().x(), 1e-9);
    EXPECT_NEAR(s.pose.T_B_L.linear().col(2).dot(before.pose.T_B_L.linear().col(2)), 1.0, 1e-12);
    EXPECT_NEAR(s.pose.T_B_L.linear().col(0).dot(before.pose.T_B_L.linear().col(0)), std::cos(20 * kDeg), 1e-9);
    // The joints reach the turned pose, and the UR pose vector is the turned flange's.
    ASSERT_TRUE(s.joints);
    const Pose fk = forwardKinematics(*s.joints);
    EXPECT_NEAR((fk.translation() - s.pose.T_B_E.translation()).norm(), 0.0, 1e-6);
    EXPECT_NEAR((fk.linear() - s.pose.T_B_E.linear()).norm(), 0.0, 1e-6);
    EXPECT_NEAR((fromUrPose(s.pose.ur).linear() - s.pose.T_B_E.linear()).norm(), 0.0, 1e-9);
  }
  // No roll brings skin 50 mm too far into the band: the shot keeps its pose and its zone.
  EXPECT_EQ(shots[3].tofZone, SafetyZone::Near);
  EXPECT_EQ(shots[3].beamRoll, 0.0);
  EXPECT_NEAR((shots[3].pose.T_B_E.linear() - nose.shots[3].pose.T_B_E.linear()).norm(), 0.0, 1e-12);
  EXPECT_EQ(plan.regions[0].outsideOperationZone, 1u);
  EXPECT_EQ(plan.regions[0].rolled, 3u);
  // Another region starts at the paper's roll.
  EXPECT_EQ(plan.regions[1].shots[0].tofZone, SafetyZone::Operation);
  EXPECT_EQ(plan.regions[1].shots[0].beamRoll, 0.0);
  EXPECT_EQ(plan.regions[1].rolled, 0u);
  EXPECT_EQ(shotsOutsideOperationZone(plan), 1u);
}

TEST_F(ShotRoll, WithoutARollStepEveryShotKeepsThePapersPose) {
  ShotPlan plan;
  plan.regions.push_back(region("nose", {shot(0.0, 0.0, 0.0)}));
  ShotRollParams params;
  params.step = 0;
  rollShotsIntoOperationZone(plan, skin, tool.tof, safety, params);
  EXPECT_EQ(plan.regions[0].shots[0].tofZone, SafetyZone::Danger);
  EXPECT_EQ(plan.regions[0].shots[0].beamRoll, 0.0);
  EXPECT_EQ(plan.regions[0].outsideOperationZone, 1u);
}

}  // namespace
}  // namespace skinlaser
