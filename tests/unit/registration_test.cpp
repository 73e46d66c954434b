// Registration of two samplings of a textured sphere cap: geometry alone cannot tell a rotation about the
// sphere's centre (the surface slides on itself), the colours can.
#include "pipeline/registration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "pipeline/cloud_filters.hpp"

using namespace skinlaser;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Skin-like texture: intensity varying over about 15 mm.
Rgb texture(const Eigen::Vector3d& x) {
  const double v = 0.5 + 0.35 * std::sin(420 * x.x()) * std::cos(380 * x.y()) + 0.1 * std::sin(700 * x.z());
  const auto c = static_cast<std::uint8_t>(std::clamp(v, 0.0, 1.0) * 255);
  return {c, c, c};
}

/// A cap of the sphere of radius 80 mm about +z, sampled at random, coloured by the texture, with normals.
Cloud cap(int n, std::uint32_t seed, const Pose& T = Pose::Identity()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  c.hasColors = c.hasNormals = true;
  const double zMin = std::cos(0.6);
  for (int i = 0; i < n; ++i) {
    const double z = zMin + (1 - zMin) * u(rng), phi = 2 * std::numbers::pi * u(rng), s = std::sqrt(1 - z * z);
    const Eigen::Vector3d dir(s * std::cos(phi), s * std::sin(phi), z);
    SurfacePoint p;
    const Eigen::Vector3d x = 0.08 * dir;
    p.c = texture(x);
    p.x = (T * x).cast<float>();
    p.n = (T.linear() * dir).cast<float>();
    c.points.push_back(p);
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  return c;
}

struct Error2 {
  double millimetres, degrees;
};
/// How far T is from the truth, at the cap's top (80 mm out) and in angle.
Error2 errorOf(const Pose& T, const Pose& truth) {
  const Pose d = T * truth.inverse();
  const Eigen::Vector3d top(0, 0, 0.08);
  return {(T * top - truth * top).norm() * 1e3, Eigen::AngleAxisd(d.linear()).angle() / kDeg};
}

}  // namespace

TEST(Registration, ColoredIcpRecoversWhatGeometryCannotSee) {
  // The source view is the cap seen 5 mm and 3 degrees off (turned about the sphere's centre).
  const Pose truth = makePose(Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix(),
                              {0.004, -0.003, 0.0});
  const Cloud target = cap(60000, 1);
  const Cloud source = cap(50000, 2, truth.inverse());
  const Pose initial = Pose::Identity();  // the robot's pose, off by the error above

  // Point-to-plane on the 2 mm voxel grids of both (as the reconstruction runs it).
  auto sourceVoxels = voxelDownsample(source, 0.002), targetVoxels = voxelDownsample(target, 0.002);
  ASSERT_TRUE(sourceVoxels && targetVoxels);
  auto geometric = pointToPlaneIcp(*sourceVoxels, *targetVoxels, initial, {0.01, {1e-6, 1e-6, 50}});
  ASSERT_TRUE(geometric) << geometric.error().message;
  auto colored = coloredIcp(source, target, initial);
  ASSERT_TRUE(colored) << colored.error().message;
  const Error2 eg = errorOf(geometric->T, truth), ec = errorOf(colored->T, truth);
  std::cout << "point-to-plane: " << eg.millimetres << " mm, " << eg.degrees << " deg, fitness " << geometric->fitness
            << ", rmse " << geometric->rmse * 1e3 << " mm, " << geometric->iterations << " iterations\n"
            << "colored: " << ec.millimetres << " mm, " << ec.degrees << " deg, fitness " << colored->fitness
            << ", rmse " << colored->rmse * 1e3 << " mm, " << colored->iterations << " iterations\n";
  EXPECT_GT(eg.degrees, 0.2);  // the surface slid on itself
  EXPECT_LT(ec.degrees, 0.5 * eg.degrees);
  EXPECT_LT(ec.millimetres, 0.3);
  EXPECT_LT(ec.degrees, 0.2);
  EXPECT_GT(colored->fitness, 0.9);
  EXPECT_TRUE(checkRegistration(*colored, initial, Eigen::Vector3d(0, 0, 0.08), {}));
}

TEST(Registration, AColourGradientNeedsFourNeighboursOrThePointKeepsOnlyItsGeometry) {
  const Pose truth = makePose(Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix(),
                              {0.004, -0.003, 0.0});
  const Cloud target = cap(60000, 1);
  const Cloud source = cap(50000, 2, truth.inverse());
  const Error2 before = errorOf(Pose::Identity(), truth);
  // No gradient fitted anywhere (more neighbours asked for than any point has): colored ICP keeps the
  // geometric term alone, and the cap slides on itself as under point-to-plane.
  ColoredIcpParams noGradients;
  noGradients.minGradientNeighbours = 1 << 30;
  auto geometric = coloredIcp(source, target, Pose::Identity(), noGradients);
  auto colored = coloredIcp(source, target, Pose::Identity());
  ASSERT_TRUE(geometric && colored);
  const Error2 eg = errorOf(geometric->T, truth), ec = errorOf(colored->T, truth);
  EXPECT_GT(eg.degrees, 0.2);
  EXPECT_LT(ec.degrees, 0.5 * eg.degrees);
  // A target sampled about 4 mm apart, sparser than the finest level's voxels: most of its points have fewer
  // than four neighbours there and fit no gradient, and the few correspondences let the colour term turn
  // the view far off (measured 118 degrees; geometry alone: 4 degrees). The guard refuses that result, so
  // the reconstruction keeps the robot's pose for the view.
  const Cloud sparse = cap(400, 7);
  auto s = coloredIcp(source, sparse, Pose::Identity());
  if (s) {
    EXPECT_TRUE(s->T.matrix().allFinite());
    const Error2 es = errorOf(s->T, truth);
    std::cout << "sparse target: " << es.millimetres << " mm, " << es.degrees << " deg, fitness " << s->fitness << "\n";
    EXPECT_FALSE(checkRegistration(*s, Pose::Identity(), Eigen::Vector3d(0, 0, 0.08), {}));
  }
  std::cout << "no gradients: " << eg.millimetres << " mm, " << eg.degrees << " deg; with them: " << ec.millimetres
            << " mm, " << ec.degrees << " deg (from " << before.millimetres << " mm, " << before.degrees << " deg)\n";
}

TEST(Registration, BadInputsAndADivergedResultAreRefused) {
  const Cloud target = cap(20000, 3);
  Cloud plain = cap(20000, 4);
  plain.hasColors = false;
  EXPECT_FALSE(coloredIcp(plain, target, Pose::Identity()));
  Cloud noNormals = target;
  noNormals.hasNormals = false;
  EXPECT_FALSE(pointToPlaneIcp(target, noNormals, Pose::Identity()));
  EXPECT_FALSE(pointToPlaneIcp(Cloud{}, target, Pose::Identity()));
  // 20 cm apart: nothing corresponds.
  const Pose far = makePose(Eigen::Matrix3d::Identity(), {0.2, 0, 0});
  auto none = pointToPlaneIcp(cap(20000, 5), target, far);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("correspondences"), std::string::npos) << none.error().message;
  EXPECT_FALSE(coloredIcp(cap(20000, 5), target, far));
  // A correction beyond the guard is refused with the numbers.
  RegistrationResult moved;
  moved.T = makePose(Eigen::Matrix3d::Identity(), {0.05, 0, 0});
  moved.fitness = 0.9;
  auto guard = checkRegistration(moved, Pose::Identity(), Eigen::Vector3d(0, 0, 0.08), {});
  ASSERT_FALSE(guard);
  EXPECT_NE(guard.error().message.find("50.0"), std::string::npos) << guard.error().message;
  // 2 degrees about an axis 0.7 m away moves the view's centre 24 mm: within the guard.
  moved.T = makePose(Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(checkRegistration(moved, Pose::Identity(), Eigen::Vector3d(0.7, 0, 0), {}));
  moved.T =
      makePose(Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(checkRegistration(moved, Pose::Identity(), Eigen::Vector3d::Zero(), {}));
  moved.T = Pose::Identity();
  moved.fitness = 0.1;
  EXPECT_FALSE(checkRegistration(moved, Pose::Identity(), Eigen::Vector3d::Zero(), {}));
}
