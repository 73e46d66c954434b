#include "pipeline/ur_pose.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace skinlaser;

namespace {
void expectRoundTrip(const Eigen::Matrix3d& R, double tol = 1e-12) {
  const Eigen::Vector3d r = rotationVectorFromMatrix(R);
  EXPECT_LE(r.norm(), M_PI + 1e-12);
  const Eigen::Matrix3d back = matrixFromRotationVector(r);
  EXPECT_LE((back - R).cwiseAbs().maxCoeff(), tol) << "r = " << r.transpose();
}
}  // namespace

TEST(UrPose, IdentityIsZeroVector) {
  EXPECT_EQ(rotationVectorFromMatrix(Eigen::Matrix3d::Identity()).norm(), 0.0);
  EXPECT_LE((matrixFromRotationVector(Eigen::Vector3d::Zero()) - Eigen::Matrix3d::Identity()).norm(), 0.0);
}

TEST(UrPose, KnownRotations) {
  const Eigen::Vector3d r = rotationVectorFromMatrix(rotZ(M_PI / 2));
  EXPECT_NEAR(r.x(), 0, 1e-15);
  EXPECT_NEAR(r.y(), 0, 1e-15);
  EXPECT_NEAR(r.z(), M_PI / 2, 1e-15);
  // The tool pointing straight down, as UR's home pose reports it: rotation of pi about x.
  const Eigen::Vector3d down = rotationVectorFromMatrix(rotX(M_PI));
  EXPECT_NEAR(std::abs(down.x()), M_PI, 1e-12);
  EXPECT_NEAR(down.y(), 0, 1e-12);
}

TEST(UrPose, RoundTripRandom) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis.normalize();
    const double theta = (u(rng) + 1) * M_PI / 2;
    expectRoundTrip(Eigen::AngleAxisd(theta, axis).toRotationMatrix(), 1e-11);
  }
}

TEST(UrPose, NearZeroAngles) {
  for (double theta : {1e-12, 1e-9, 1e-7, 1e-5, 1e-4, 2e-4}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
    const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
    const Eigen::Vector3d r = rotationVectorFromMatrix(R);
    EXPECT_NEAR(r.norm(), theta, 1e-15 + 1e-9 * theta);
    EXPECT_GT(r.normalized().dot(axis), 1 - 1e-6);
    expectRoundTrip(R, 1e-14);
  }
}

TEST(UrPose, NearPiAngles) {
  for (double eps : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 5e-4, 2e-3}) {
    for (const Eigen::Vector3d& a :
         {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1),
          Eigen::Vector3d(1, 1, 1).normalized(), Eigen::Vector3d(-0.3, 0.9, 0.1).normalized()}) {
      const double theta = M_PI - eps;
      const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, a).toRotationMatrix();
      const Eigen::Vector3d r = rotationVectorFromMatrix(R);
      EXPECT_NEAR(r.norm(), theta, 1e-7) << "eps " << eps;
      // At exactly pi both signs describe the same rotation; otherwise the axis must match.
      if (eps > 0) {
        EXPECT_GT(r.normalized().dot(a), 1 - 1e-6) << "eps " << eps;
      }
      expectRoundTrip(R, 1e-9);
    }
  }
}

TEST(UrPose, PoseRoundTrip) {
  Pose T = makePose(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.2, -0.5, 0.8).normalized()).toRotationMatrix(),
                    {0.4, -0.1, 0.3});
  const UrPose p = toUrPose(T);
  EXPECT_DOUBLE_EQ(p.v[0], 0.4);
  EXPECT_DOUBLE_EQ(p.v[1], -0.1);
  EXPECT_DOUBLE_EQ(p.v[2], 0.3);
  const Pose back = fromUrPose(p);
  EXPECT_LE((back.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(UrPose, PaperAxisVectorMatchesSkewPart) {
  // The paper's u = [b_z - g_y, g_x - a_z, a_y - b_x] has norm 2 sin(theta).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 0.6, 0.8)).toRotationMatrix();
  const Eigen::Vector3d u(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  EXPECT_NEAR(u.norm(), 2 * std::sin(1.1), 1e-12);
  EXPECT_GT(u.normalized().dot(rotationVectorFromMatrix(R).normalized()), 1 - 1e-12);
}

TEST(Transform, OrthonormalizeAndAngle) {
  Eigen::Matrix3d R = rotY(0.3);
  R(0, 1) += 1e-3;
  const Eigen::Matrix3d Q = orthonormalize(R);
  EXPECT_NEAR((Q.transpose() * Q - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(Q.determinant(), 1, 1e-12);
  EXPECT_NEAR(rotationAngleBetween(makePose(rotZ(0.1), {0, 0, 0}), makePose(rotZ(0.4), {1, 0, 0})), 0.3, 1e-12);
}
