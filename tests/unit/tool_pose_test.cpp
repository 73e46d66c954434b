// Tool pose per shot (paper IV-B): beam along the inward normal, alpha = beta_B x gamma, beta = gamma x alpha,
// the fallback where gamma is parallel to beta_B, the standoff, the flange from T_E_L, bad inputs.
#include "pipeline/tool_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pipeline/cell_config.hpp"

using namespace skinlaser;

namespace {

void expectRotation(const Eigen::Matrix3d& R) {
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

}  // namespace

TEST(ToolPose, BeamIntoTheSkinAndThePapersAxes) {
  ToolPoseParams params;
  params.T_E_L = defaultCellConfig().endEffector.T_E_L;
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d p(0.7 + 0.05 * g(rng), 0.05 * g(rng), 0.3 + 0.05 * g(rng));
    auto t = toolPoseForShot(p, n, params);
    ASSERT_TRUE(t) << t.error().message;
    const Eigen::Matrix3d R = t->T_B_L.linear();
    expectRotation(R);
    EXPECT_LT((R.col(2) + n).norm(), 1e-12);  // gamma = -n
    if (std::abs(n.dot(Eigen::Vector3d::UnitY())) < 0.99) {
      // alpha is along beta_B x gamma, so it is normal to the base's y axis.
      EXPECT_LT((R.col(0) - Eigen::Vector3d::UnitY().cross(R.col(2)).normalized()).norm(), 1e-12);
    }
    EXPECT_LT((R.col(1) - R.col(2).cross(R.col(0))).norm(), 1e-12);
    EXPECT_LT((t->T_B_L.translation() - p).norm(), 1e-12);  // standoff 0: the focal point on the skin
    EXPECT_LT(((t->T_B_E * params.T_E_L).matrix() - t->T_B_L.matrix()).norm(), 1e-12);
    EXPECT_LT((fromUrPose(t->ur).matrix() - t->T_B_E.matrix()).norm(), 1e-9);
  }
}

TEST(ToolPose, FaceFacingTheRobotGivesTheToolAlongPlusX) {
  // Skin normal -x (facing the robot): gamma = +x, alpha = y x x = -z, beta = x x -z = +y.
  auto t = toolPoseForShot({0.7, 0.0, 0.3}, {-1, 0, 0}, {});
  ASSERT_TRUE(t);
  EXPECT_LT((t->T_B_L.linear().col(0) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((t->T_B_L.linear().col(1) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((t->T_B_L.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

TEST(ToolPose, NormalParallelToTheReferenceAxisUsesTheFallback) {
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0.01, 0.9999, 0.0).normalized()}) {
    auto t = toolPoseForShot({0.5, 0.2, 0.3}, n, {});
    ASSERT_TRUE(t) << t.error().message;
    expectRotation(t->T_B_L.linear());
    EXPECT_LT((t->T_B_L.linear().col(2) + n).norm(), 1e-12);
    EXPECT_TRUE(t->T_B_L.matrix().allFinite());
  }
}

TEST(ToolPose, StandoffMovesTheFocalPointOutAlongTheNormal) {
  ToolPoseParams params;
  params.standoff = 0.002;
  const Eigen::Vector3d n = Eigen::Vector3d(-1, 0.2, 0.1).normalized();
  auto t = toolPoseForShot({0.7, 0.0, 0.3}, 3.0 * n, params);  // the normal need not be unit
  ASSERT_TRUE(t);
  EXPECT_LT((t->T_B_L.translation() - (Eigen::Vector3d(0.7, 0.0, 0.3) + 0.002 * n)).norm(), 1e-12);
}

TEST(ToolPose, BadInputsAreRefused) {
  EXPECT_FALSE(toolPoseForShot({0, 0, 0}, {0, 0, 0}, {}));
  EXPECT_FALSE(toolPoseForShot({std::nan(""), 0, 0}, {0, 0, 1}, {}));
  EXPECT_FALSE(toolPoseForShot({0, 0, 0}, {0, std::nan(""), 1}, {}));
  ToolPoseParams p;
  p.standoff = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(toolPoseForShot({0, 0, 0}, {0, 0, 1}, p));
}
