// UR5 forward/inverse kinematics, Jacobian, singularity measures and the reachability check.
#include "pipeline/ur5_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "pipeline/ur_pose.hpp"

namespace skinlaser {
namespace {

constexpr double kPi = std::numbers::pi;

double positionError(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}
double rotationError(const Pose& a, const Pose& b) {
  return (a.linear() - b.linear()).cwiseAbs().maxCoeff();
}

double wrappedDistance(const Joints& a, const Joints& b) {
  double m = 0;
  for (int i = 0; i < 6; ++i) m = std::max(m, std::abs(wrapToPi(a[i] - b[i])));
  return m;
}

Joints randomJoints(std::mt19937& rng, double range = kPi) {
  std::uniform_real_distribution<double> u(-range, range);
  Joints q;
  for (double& v : q) v = u(rng);
  return q;
}

// An implementation of the DH chain independent of the library's matrix layout.
Pose referenceFk(const Joints& q) {
  const DhParams dh = DhParams::ur5();
  Pose T = Pose::Identity();
  for (int i = 0; i < 6; ++i) {
    T = T * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, dh.d[i]) *
        Eigen::Translation3d(dh.a[i], 0, 0) * Eigen::AngleAxisd(dh.alpha[i], Eigen::Vector3d::UnitX());
  }
  return T;
}

TEST(Ur5Kinematics, ZeroJointsGiveThePublishedZeroPose) {
  // By hand: A_i = Tz(d_i) Tx(a_i) Rx(alpha_i). x = a2 + a3, y = -(d4 + d6), z = d1 - d5, R = Rx(pi/2).
  const Pose T = forwardKinematics({0, 0, 0, 0, 0, 0});
  EXPECT_NEAR(T.translation().x(), -0.81725, 1e-12);
  EXPECT_NEAR(T.translation().y(), -0.19145, 1e-12);
  EXPECT_NEAR(T.translation().z(), -0.005491, 1e-12);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_LT((T.linear() - R).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Ur5Kinematics, UprightPoseByHand) {
  // Arm straight up: z = d1 - a2 - a3 + d5, flange axis along -y at y = -(d4 + d6).
  const Pose T = forwardKinematics({0, -kPi / 2, 0, -kPi / 2, 0, 0});
  EXPECT_NEAR(T.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(T.translation().y(), -0.19145, 1e-12);
  EXPECT_NEAR(T.translation().z(), 1.001059, 1e-12);
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(-1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(0, -1, 0);
  EXPECT_LT((T.linear() - R).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Ur5Kinematics, ForwardMatchesIndependentChain) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Joints q = randomJoints(rng, 2 * kPi);
    const Pose a = forwardKinematics(q), b = referenceFk(q);
    ASSERT_LT(positionError(a, b), 1e-12);
    ASSERT_LT(rotationError(a, b), 1e-12);
  }
}

TEST(Ur5Kinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  const double h = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Joints q = randomJoints(rng);
    const Eigen::Matrix<double, 6, 6> J = jacobian(q);
    for (int i = 0; i < 6; ++i) {
      Joints qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose Tp = forwardKinematics(qp), Tm = forwardKinematics(qm);
      const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d w = rotationVectorFromMatrix(Tp.linear() * Tm.linear().transpose()) / (2 * h);
      EXPECT_LT((v - J.block<3, 1>(0, i)).norm(), 1e-8);
      EXPECT_LT((w - J.block<3, 1>(3, i)).norm(), 1e-8);
    }
  }
}

TEST(Ur5Kinematics, InverseRoundTripsThousandsOfRandomPoses) {
  std::mt19937 rng(1234);
  int generic = 0, eight = 0;
  double worstPos = 0, worstRot = 0;
  for (int n = 0; n < 5000; ++n) {
    const Joints q = randomJoints(rng);
    const Joints seed = randomJoints(rng);
    const Pose T = forwardKinematics(q);
    const std::vector<Joints> solutions = inverseKinematics(T, seed);
    ASSERT_FALSE(solutions.empty()) << "n=" << n;
    ASSERT_LE(solutions.size(), 8u);
    bool foundOriginal = false;
    for (const Joints& s : solutions) {
      for (double v : s) {
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_LE(std::abs(v), 2 * kPi);
      }
      const Pose Ts = forwardKinematics(s);
      worstPos = std::max(worstPos, positionError(Ts, T));
      worstRot = std::max(worstRot, rotationError(Ts, T));
      if (wrappedDistance(s, q) < 1e-6) foundOriginal = true;
    }
    const SingularityMeasure m = singularityMeasure(q);
    if (m.wrist > 0.05 && m.elbow > 0.05 && m.shoulder > 0.01) {
      ++generic;
      EXPECT_TRUE(foundOriginal) << "n=" << n;
      // Away from singularities the solutions are distinct configurations, not copies of one.
      if (solutions.size() == 8) {
        ++eight;
        for (size_t i = 0; i < solutions.size(); ++i) {
          for (size_t j = i + 1; j < solutions.size(); ++j) {
            ASSERT_GT(wrappedDistance(solutions[i], solutions[j]), 1e-6) << "n=" << n;
          }
        }
      }
    }
  }
  EXPECT_LT(worstPos, 1e-9);
  EXPECT_LT(worstRot, 1e-9);
  EXPECT_GT(generic, 3000);
  // Some configurations of a pose lie out of reach (the other shoulder side is farther away), so not every
  // pose has 8; most random ones do.
  EXPECT_GT(eight, generic / 2);
  std::printf(
      "round trip: worst position error %.3g m, worst rotation element error %.3g, %d generic poses, "
      "%d with 8 solutions\n",
      worstPos, worstRot, generic, eight);
}

TEST(Ur5Kinematics, GenericPoseHasEightDistinctSolutions) {
  // Tool pointing down 0.3 m in front of the base: every shoulder/elbow/wrist combination reaches it.
  const Pose T = makePose(rotX(kPi), {0.3, -0.2, 0.3});
  const Joints seed = {-0.3, -1.7, -1.7, 1.9, -1.57, 1.3};
  const std::vector<Joints> solutions = inverseKinematics(T, seed);
  ASSERT_EQ(solutions.size(), 8u);
  for (const Joints& s : solutions) {
    EXPECT_LT(positionError(forwardKinematics(s), T), 1e-12);
    EXPECT_LT(rotationError(forwardKinematics(s), T), 1e-12);
  }
  for (size_t i = 0; i < solutions.size(); ++i) {
    for (size_t j = i + 1; j < solutions.size(); ++j) EXPECT_GT(wrappedDistance(solutions[i], solutions[j]), 0.1);
  }
  // Nearest the seed first.
  for (size_t i = 1; i < solutions.size(); ++i) {
    double d0 = 0, di = 0;
    for (int k = 0; k < 6; ++k) {
      d0 += std::pow(solutions[0][k] - seed[k], 2);
      di += std::pow(solutions[i][k] - seed[k], 2);
    }
    EXPECT_LE(d0, di);
  }
  EXPECT_LT(wrappedDistance(solutions.front(), {-0.2804, -1.7291, -1.7410, 1.8993, -1.5708, 1.2903}), 1e-3);
}

TEST(Ur5Kinematics, ClosestSolutionTakesTheSeedsBranch) {
  // The same pose, asked for with seeds on other 2*pi branches, returns joints on those branches.
  const Joints q = {0.4, -1.1, 1.3, -1.7, 1.2, 0.6};
  const Joints seed = {0.4 - 2 * kPi, -1.1, 1.3, -1.7 + 2 * kPi, 1.2, 0.6 - 2 * kPi};
  const auto s = closestIkSolution(forwardKinematics(q), seed);
  ASSERT_TRUE(s.has_value());
  for (int i = 0; i < 6; ++i) EXPECT_NEAR((*s)[i], seed[i], 1e-12) << "joint " << i;
  // A seed beyond 2*pi (outside the joint range) still gives solutions inside [-2pi, 2pi].
  const auto t = closestIkSolution(forwardKinematics(q), {0.4, -1.1, 1.3, -1.7, 1.2, 0.6 + 4 * kPi});
  ASSERT_TRUE(t.has_value());
  for (double v : *t) EXPECT_LE(std::abs(v), 2 * kPi);
}

TEST(Ur5Kinematics, UnreachableTargetsAreReported) {
  const Pose far = makePose(Eigen::Matrix3d::Identity(), {1.2, 0.3, 0.4});
  EXPECT_TRUE(inverseKinematics(far, {}).empty());
  auto r = checkReachable(far, {});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Unreachable);
  EXPECT_EQ(r.error().message.rfind("out of reach", 0), 0u) << r.error().message;

  // Wrist point on the base axis: closer than d4, no shoulder solution.
  const Pose axis = makePose(rotX(kPi), {0.0, 0.0, 0.5 - 0.0823});
  r = checkReachable(axis, {});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("base axis"), std::string::npos) << r.error().message;

  Pose nan = far;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(inverseKinematics(nan, {}).empty());
  r = checkReachable(nan, {});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
}

void expectNearSingularHandled(const Joints& q, const std::string& expectedReason) {
  const Pose T = forwardKinematics(q);
  const std::vector<Joints> solutions = inverseKinematics(T, q);
  ASSERT_FALSE(solutions.empty()) << expectedReason;
  for (const Joints& s : solutions) {
    for (double v : s) ASSERT_TRUE(std::isfinite(v)) << expectedReason;
    EXPECT_LT(positionError(forwardKinematics(s), T), 1e-7) << expectedReason;
    EXPECT_LT(rotationError(forwardKinematics(s), T), 1e-7) << expectedReason;
  }
  const auto r = checkReachable(T, q);
  ASSERT_FALSE(r.has_value()) << expectedReason;
  EXPECT_EQ(r.error().message.rfind(expectedReason, 0), 0u) << r.error().message;
}

TEST(Ur5Kinematics, NearSingularPosesGiveFiniteSolutionsAndAreRejected) {
  expectNearSingularHandled({0.3, -1.2, 1.4, -1.5, 0.0, 0.7}, "wrist singularity");
  expectNearSingularHandled({0.3, -1.2, 1.4, -1.5, 1e-9, 0.7}, "wrist singularity");
  expectNearSingularHandled({0.3, -1.2, 1.4, -1.5, kPi, 0.7}, "wrist singularity");
  expectNearSingularHandled({0.3, -1.2, 0.0, -1.5, 1.0, 0.7}, "elbow singularity");
  expectNearSingularHandled({0.3, -1.2, 1e-9, -1.5, 1.0, 0.7}, "elbow singularity");
  // Shoulder: wrist point in the plane of axes 1 and 2, a2 c2 + a3 c23 + d5 s234 = 0, here with s234 = 0.
  const double a2 = DhParams::ur5().a[1], a3 = DhParams::ur5().a[2], x = 0.3;
  const double q2 = -kPi / 2 + x, q3 = std::asin(-a2 * std::sin(x) / a3) - x;
  const Joints s = {0.3, q2, q3, -(q2 + q3), 0.8, 0.2};
  EXPECT_LT(singularityMeasure(s).shoulder, 1e-12);
  expectNearSingularHandled(s, "shoulder singularity");
}

TEST(Ur5Kinematics, JointLimitIsReported) {
  const Joints q = {2.0, -1.1, 1.3, -1.7, 1.2, 0.6};
  JointLimits limits;
  limits.positionMin[0] = -0.5;
  limits.positionMax[0] = 0.5;
  const auto r = checkReachable(forwardKinematics(q), q, limits);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().message.rfind("joint limit", 0), 0u) << r.error().message;
  const auto ok = checkReachable(forwardKinematics(q), q);
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_LT(wrappedDistance(*ok, q), 1e-12);
}

TEST(Ur5Kinematics, SingularityDistancesInClosedFormMatchTheFrames) {
  // The shoulder distance as its definition says: the wrist point (origin of frame 5) along x1, from the
  // origin of frame 1; on the UR5 and on an arm with other lengths and joint offsets.
  DhParams other = DhParams::ur5();
  other.a = {0.0, -0.61, -0.57, 0.0, 0.0, 0.0};
  other.d = {0.128, 0.0, 0.0, 0.164, 0.116, 0.092};
  other.thetaOffset = {0.01, -0.02, 0.015, 0.0, -0.01, 0.02};
  std::mt19937 rng(9);
  for (const DhParams& dh : {DhParams::ur5(), other}) {
    for (int n = 0; n < 200; ++n) {
      const Joints q = randomJoints(rng);
      const std::array<Pose, 7> frames = jointFrames(q, dh);
      const double shoulder =
          std::abs(frames[1].linear().col(0).dot(frames[5].translation() - frames[1].translation()));
      const SingularityMeasure m = singularityDistances(q, dh);
      EXPECT_NEAR(m.shoulder, shoulder, 1e-12);
      EXPECT_NEAR(m.wrist, std::abs(std::sin(q[4] + dh.thetaOffset[4])), 1e-15);
      EXPECT_NEAR(m.elbow, std::abs(std::sin(q[2] + dh.thetaOffset[2])), 1e-15);
      EXPECT_EQ(m.manipulability, 0.0);
    }
  }
}

TEST(Ur5Kinematics, ManipulabilityFactorsIntoTheThreeSingularities) {
  // det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234) for the UR geometry, so |det J| is the product.
  const DhParams dh = DhParams::ur5();
  std::mt19937 rng(5);
  for (int n = 0; n < 100; ++n) {
    const Joints q = randomJoints(rng);
    const SingularityMeasure m = singularityMeasure(q);
    const double product = std::abs(dh.a[1] * dh.a[2]) * m.elbow * m.wrist * m.shoulder;
    EXPECT_NEAR(m.manipulability, product, 1e-12 + 1e-9 * product);
  }
}

}  // namespace
TEST(Ur5Kinematics, FindReachableTakesAnotherBranchWhenTheSeedsIsSingular) {
  // Wrist-singular in the seed's branch (q5 = 0); the shoulder-flipped branches put the wrist elsewhere.
  const Joints q = {0.3, -1.2, 1.4, -1.5, 0.0, 0.7};
  const Pose T = forwardKinematics(q);
  ASSERT_FALSE(checkReachable(T, q).has_value());
  const auto r = findReachable(T, q);
  if (r) {
    const SingularityMeasure m = singularityMeasure(*r);
    EXPECT_GE(m.wrist, SingularityMargins{}.wrist);
    EXPECT_GE(m.elbow, SingularityMargins{}.elbow);
    EXPECT_GE(m.shoulder, SingularityMargins{}.shoulder);
    EXPECT_LT(positionError(forwardKinematics(*r), T), 1e-9);
    EXPECT_LT(rotationError(forwardKinematics(*r), T), 1e-9);
  } else {
    EXPECT_NE(r.error().message.find("in every solution"), std::string::npos) << r.error().message;
  }
  // A clear pose: both give the seed's own solution.
  const Joints clear = {0.3, -1.2, 1.4, -1.5, 1.0, 0.7};
  const auto a = checkReachable(forwardKinematics(clear), clear);
  const auto b = findReachable(forwardKinematics(clear), clear);
  ASSERT_TRUE(a && b);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR((*a)[i], clear[i], 1e-9);
    EXPECT_NEAR((*b)[i], clear[i], 1e-9);
  }
}

}  // namespace skinlaser
