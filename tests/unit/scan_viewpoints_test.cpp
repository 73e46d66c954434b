// The scan's viewpoints around the face of the seated patient of the default cell.
#include "pipeline/scan_viewpoints.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "pipeline/cell_config.hpp"

using namespace skinlaser;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// The paper's face frame of the simulated head: x to the patient's right eye, y up, z into the face (the
/// head's mesh frame H has x to the left eye and z out of the face).
Pose faceOfSimulatedHead(const CellConfig& c) {
  return c.sim.T_B_H * makePose(Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix(), {0, 0.03, 0.06});
}

ViewpointParams defaults(const CellConfig& c) {
  ViewpointParams p;
  p.T_E_C = c.endEffector.T_E_C;
  p.seed = {0, -1.57, 1.57, -1.57, -1.57, 0};
  return p;
}

}  // namespace

TEST(ScanViewpoints, SevenViewsAroundTheSeatedFaceAllReachableLookingAtIt) {
  const CellConfig c = defaultCellConfig();
  const Pose T_B_F = faceOfSimulatedHead(c);
  auto plan = planViewpoints(T_B_F, defaults(c));
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_TRUE(plan->skipped.empty()) << plan->skipped.front().unreachable;
  ASSERT_EQ(plan->visit.size(), 7u);
  EXPECT_EQ(plan->visit.front().kind, ViewpointKind::Frontal);
  int longitudinal = 0, latitudinal = 0;
  for (const Viewpoint& v : plan->visit) {
    // d_min from the face's origin, which lies on the optical axis.
    const Eigen::Vector3d faceInC = v.T_B_C.inverse() * T_B_F.translation();
    EXPECT_NEAR(faceInC.z(), 0.40, 1e-12) << toString(v.kind) << " " << v.angle;
    EXPECT_NEAR(faceInC.head<2>().norm(), 0.0, 1e-12);
    // Turned by phi_i from the frontal view about F's x (latitudinal) or y (longitudinal).
    const Eigen::Vector3d axisInF = T_B_F.linear().transpose() * v.T_B_C.linear().col(2);
    EXPECT_NEAR(std::acos(axisInF.z()), std::abs(v.angle), 1e-9);
    if (v.kind == ViewpointKind::Longitudinal) {
      ++longitudinal;
      EXPECT_NEAR(axisInF.y(), 0.0, 1e-12);
    } else if (v.kind == ViewpointKind::Latitudinal) {
      ++latitudinal;
      EXPECT_NEAR(axisInF.x(), 0.0, 1e-12);
    }
    // Upright: the image's y (down) against the face's y (up).
    EXPECT_LT((T_B_F.linear().transpose() * v.T_B_C.linear().col(1)).y(), -0.9);
    // The flange pose is the camera's through the hand-eye calibration, and the joints reach it.
    ASSERT_TRUE(v.joints);
    EXPECT_LT((forwardKinematics(*v.joints).matrix() - v.T_B_E.matrix()).norm(), 1e-9);
    EXPECT_TRUE((v.T_B_E * c.endEffector.T_E_C).matrix().isApprox(v.T_B_C.matrix(), 1e-12));
  }
  EXPECT_EQ(longitudinal, 4);  // +-20, +-40 deg
  EXPECT_EQ(latitudinal, 2);   // +-20 deg
  // The visiting order is the shortest of all (the frontal view first).
  double worst = 0;
  std::vector<Joints> made;
  for (const Viewpoint& v : plan->visit) made.push_back(*v.joints);
  std::sort(made.begin() + 1, made.end());
  double best = std::numeric_limits<double>::infinity();
  do {
    double c2 = 0;
    Joints last = defaults(c).seed;
    for (const Joints& q : made) {
      double m = 0;
      for (std::size_t j = 0; j < 6; ++j) m = std::max(m, std::abs(q[j] - last[j]));
      c2 += m;
      last = q;
    }
    best = std::min(best, c2);
    worst = std::max(worst, c2);
  } while (std::next_permutation(made.begin() + 1, made.end()));
  EXPECT_NEAR(plan->travel, best, 1e-9);
  EXPECT_LT(plan->travel, worst);
}

TEST(ScanViewpoints, UnreachableViewsAreReportedAndSkipped) {
  const CellConfig c = defaultCellConfig();
  // Views 80 degrees round the face: out of the arm's reach, reported with the reason.
  ViewpointParams p = defaults(c);
  p.count = 9;
  p.angle = 40 * kDeg;
  auto plan = planViewpoints(faceOfSimulatedHead(c), p);
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_EQ(plan->visit.size() + plan->skipped.size(), 9u);
  EXPECT_EQ(plan->skipped.size(), 2u);
  for (const Viewpoint& v : plan->skipped) {
    EXPECT_NEAR(std::abs(v.angle), 80 * kDeg, 1e-9);
    EXPECT_FALSE(v.joints);
    EXPECT_FALSE(v.unreachable.empty());
  }
  for (const Viewpoint& v : plan->visit) EXPECT_TRUE(v.joints);
}

TEST(ScanViewpoints, BadRequestsAndAFaceOutOfReachGetAReason) {
  const CellConfig c = defaultCellConfig();
  const Pose T_B_F = faceOfSimulatedHead(c);
  ViewpointParams p = defaults(c);
  p.count = 0;
  EXPECT_FALSE(planViewpoints(T_B_F, p));
  p = defaults(c);
  p.count = 9;
  p.angle = 45 * kDeg;  // +-90 deg for the second pair
  EXPECT_FALSE(planViewpoints(T_B_F, p));
  p = defaults(c);
  p.distance = 0;
  EXPECT_FALSE(planViewpoints(T_B_F, p));
  const Pose far = makePose(Eigen::Matrix3d::Identity(), {1.5, 0, 0}) * T_B_F;
  auto none = planViewpoints(far, defaults(c));
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::Unreachable);
  EXPECT_NE(none.error().message.find("frontal"), std::string::npos) << none.error().message;
}
