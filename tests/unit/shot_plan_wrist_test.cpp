// A row of shots whose skin turns through the direction of the UR5's wrist axis: the beam along the normal
// would take joint 5 through zero between two shots. The plan tilts those shots' beams by a few degrees
// so that the moves from shot to shot along a row are ones the arm can follow: the treatment hops only
// between rows.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "pipeline/cell_config.hpp"
#include "pipeline/shot_plan.hpp"
#include "pipeline/treatment_motion.hpp"
#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

/// Joints at which the wrist is singular (q5 = 0), the flange in front of the robot as over a cheek.
const Joints kSingular = {0.3, -1.3, 1.7, -2.0, 0.0, 0.5};

struct Cylinder {
  std::vector<SurfacePoint> points;
  double pointArea = 0;
};

/// Skin curved round an axis across the beam of kSingular's pose: 60 mm along the curve (which the rows
/// follow), 14 mm along the axis, radius 40 mm, its middle line's normal pointing back along that beam.
Cylinder skinAcrossTheWristAxis(const Pose& T_E_L) {
  const Pose T_B_L = forwardKinematics(kSingular) * T_E_L;
  const Eigen::Vector3d beam = T_B_L.linear().col(2), focus = T_B_L.translation();
  const Eigen::Vector3d axis = T_B_L.linear().col(0), across = axis.cross(beam);
  const double radius = 0.04, step = 0.4e-3;
  const Eigen::Vector3d centre = focus + radius * beam;
  Cylinder c;
  c.pointArea = step * step;
  for (double arc = -0.03; arc <= 0.03; arc += step) {
    const double theta = arc / radius;
    const Eigen::Vector3d n = -std::cos(theta) * beam + std::sin(theta) * across;
    for (double s = -0.007; s <= 0.007; s += step) {
      c.points.push_back(test::surfacePoint(centre + radius * n + s * axis, n));
    }
  }
  return c;
}

/// Hops between two shots of the same row (the treatment's joint moves named "hop to shot N").
std::size_t hopsAlongRows(const TreatmentMotion& motion, const RegionPlan& region) {
  std::size_t n = 0;
  const std::string tag = "hop to shot ";
  for (const MotionStep& step : motion.steps) {
    const auto at = step.what.find(tag);
    if (step.kind != MotionStep::Kind::Joint || at == std::string::npos) continue;
    const std::size_t shot = std::stoul(step.what.substr(at + tag.size())) - 1;
    std::size_t before = shot;
    while (before > 0 && !region.shots[--before].joints) {
    }
    n += region.shots[before].row == region.shots[shot].row;
  }
  return n;
}

ShotPlanParams wristParams() {
  ShotPlanParams p;
  p.layout.pattern = ShotPattern::Hex;
  p.tool.T_E_L = defaultCellConfig().endEffector.T_E_L;
  p.seed = kSingular;
  return p;
}

}  // namespace

TEST(ShotPlan, ARowTurningThroughTheWristAxisIsTiltedAroundIt) {
  const ShotPlanParams params = wristParams();
  const Cylinder skin = skinAcrossTheWristAxis(params.tool.T_E_L);
  const std::vector<FaceRegion> labels(skin.points.size(), FaceRegion::LeftCheek);
  const std::vector<FaceRegion> regions{FaceRegion::LeftCheek};
  TreatmentMotionParams motionParams;
  motionParams.T_E_L = params.tool.T_E_L;

  // The beam kept on the normal: the shots nearest the wrist's axis are out of reach, and moves between
  // shots on the two sides of it pass the singularity: the treatment hops.
  ShotPlanParams untilted = params;
  untilted.maxBeamTilt = 0;
  auto straight = planShots(skin.points, labels, regions, untilted);
  ASSERT_TRUE(straight);
  const RegionPlan& s = straight->regions.front();
  ASSERT_FALSE(s.error) << s.error->message;
  EXPECT_GT(s.unreachable, 0u);
  auto hopping = planTreatmentMotion(*straight, kSingular, motionParams);
  ASSERT_TRUE(hopping) << hopping.error().message;
  EXPECT_GE(hopsAlongRows(*hopping, s), 1u);

  auto plan = planShots(skin.points, labels, regions, params);
  ASSERT_TRUE(plan);
  const RegionPlan& r = plan->regions.front();
  ASSERT_FALSE(r.error) << r.error->message;
  ASSERT_GT(r.shots.size(), 40u);
  EXPECT_EQ(r.unreachable, 0u);
  EXPECT_GT(r.tilted, 0u);
  std::size_t tilted = 0;
  for (const PlannedShot& shot : r.shots) {
    ASSERT_TRUE(shot.joints);
    EXPECT_LE(shot.beamTilt, params.maxBeamTilt + 1e-9);
    // The beam still points into the skin, as far off the normal as the tilt says.
    const Eigen::Vector3d beam = shot.pose.T_B_L.linear().col(2);
    EXPECT_NEAR(std::acos(std::clamp(-beam.dot(shot.normal), -1.0, 1.0)), shot.beamTilt, 1e-6);
    EXPECT_GE(singularityMeasure(*shot.joints).wrist, SingularityMargins{}.wrist - 1e-9);
    tilted += shot.beamTilt > 0;
  }
  EXPECT_EQ(tilted, r.tilted);
  auto motion = planTreatmentMotion(*plan, kSingular, motionParams);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->shots, r.shots.size());
  EXPECT_EQ(hopsAlongRows(*motion, r), 0u);
  EXPECT_LE(motion->hops, hopping->hops);
  std::cout << r.shots.size() << " shots, " << r.tilted << " tilted; beam on the normal: " << s.shots.size()
            << " shots, " << s.unreachable << " unreachable, " << hopping->hops << " hops ("
            << hopsAlongRows(*hopping, s) << " along rows); tilted: " << motion->hops << " hops\n";
}

TEST(ShotPlan, AbsurdMotionParametersForTheMoveChecksAreRefused) {
  // The plan checks the moves along its rows with the treatment's motion parameters: a tool speed of 0
  // would fail every check (beams tilted, hops, no reason given); it is refused up front instead.
  ShotPlanParams params = wristParams();
  const Cylinder skin = skinAcrossTheWristAxis(params.tool.T_E_L);
  const std::vector<FaceRegion> labels(skin.points.size(), FaceRegion::LeftCheek);
  const std::vector<FaceRegion> regions{FaceRegion::LeftCheek};
  params.motion.toolSpeed = 0;
  auto plan = planShots(skin.points, labels, regions, params);
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(plan.error().message.find("tool speed"), std::string::npos) << plan.error().message;
  // Without the reachability check the motion is not used, and the plan goes ahead.
  params.checkReachability = false;
  EXPECT_TRUE(planShots(skin.points, labels, regions, params));
}

TEST(ShotPlan, PointsOfAnUnknownLabelStayUncoveredAndAnEmptyRegionFailsAlone) {
  ShotPlanParams params = wristParams();
  params.checkReachability = false;
  const Cylinder skin = skinAcrossTheWristAxis(params.tool.T_E_L);
  // A strip along one side of the skin carries a label byte that names no region (a corrupt file's): the
  // plan goes ahead, and no disk covers that skin.
  const FaceRegion unknown = static_cast<FaceRegion>(200);
  const Eigen::Vector3d axis = (forwardKinematics(kSingular) * params.tool.T_E_L).linear().col(0);
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();  // on the skin's middle line, along the axis
  for (const SurfacePoint& p : skin.points) middle += p.x.cast<double>();
  middle /= static_cast<double>(skin.points.size());
  std::vector<FaceRegion> labels;
  std::vector<Eigen::Vector3d> strip;
  for (const SurfacePoint& p : skin.points) {
    const bool inStrip = (p.x.cast<double>() - middle).dot(axis) > 0.003;
    labels.push_back(inStrip ? unknown : FaceRegion::LeftCheek);
    if (inStrip) strip.push_back(p.x.cast<double>());
  }
  ASSERT_FALSE(strip.empty());
  // The nose has no point at all: its plan fails, the cheek's goes ahead.
  const std::vector<FaceRegion> regions{FaceRegion::LeftCheek, FaceRegion::Nose};
  auto plan = planShots(skin.points, labels, regions, params);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->regions.size(), 2u);
  const RegionPlan& cheek = plan->regions[0];
  EXPECT_FALSE(cheek.error) << cheek.error->message;
  EXPECT_GT(cheek.shots.size(), 10u);
  EXPECT_TRUE(plan->regions[1].error);
  const double r = 0.5 * params.layout.spotDiameter;
  for (const PlannedShot& shot : cheek.shots) {
    for (const Eigen::Vector3d& x : strip) EXPECT_GE((x - shot.position).norm(), r * (1 - 1e-6));
  }
  // More regions than labels can name are refused up front.
  const std::vector<FaceRegion> many(65, FaceRegion::LeftCheek);
  auto refused = planShots(skin.points, labels, many, params);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::InvalidArgument);
}
