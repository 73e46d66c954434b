// The face pose from the eyes and depth (paper eqs. 1-2) on a synthetic camera view: the eye landmarks of a
// known face projected with K, the depth image of the plane through the eyes (millimetres, as the camera
// gives it).
#include "pipeline/face_pose.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

using namespace skinlaser;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const CameraIntrinsics kK{640, 480, 570.0, 570.0, 320.0, 240.0};

struct View {
  Landmarks2d landmarks{};
  Image16 depth;
  Eigen::Vector3d rightEye, leftEye;  // true eye centres in C
};

/// A face at T_C_F (x to the patient's right eye, z into the face): eyes 62 mm apart, each outlined by six
/// landmarks on an ellipse 24 x 10 mm in the face plane; depth = the face plane, rounded to millimetres.
View makeView(const Pose& T_C_F) {
  View v;
  v.rightEye = T_C_F * Eigen::Vector3d(0.031, 0, 0);
  v.leftEye = T_C_F * Eigen::Vector3d(-0.031, 0, 0);
  for (int eye = 0; eye < 2; ++eye) {
    const double cx = eye == 0 ? 0.031 : -0.031;
    for (int k = 0; k < 6; ++k) {
      const double phi = 2 * std::numbers::pi * k / 6;
      const Eigen::Vector3d p = T_C_F * Eigen::Vector3d(cx + 0.012 * std::cos(phi), 0.005 * std::sin(phi), 0);
      v.landmarks[static_cast<std::size_t>(36 + 6 * eye + k)] = kK.project(p) - Eigen::Vector2d(0.5, 0.5);
    }
  }
  const Eigen::Vector3d n = T_C_F.linear().col(2);
  v.depth = Image16(kK.width, kK.height);
  for (int y = 0; y < kK.height; ++y) {
    for (int x = 0; x < kK.width; ++x) {
      const Eigen::Vector3d d((x + 0.5 - kK.cx) / kK.fx, (y + 0.5 - kK.cy) / kK.fy, 1.0);
      const double z = n.dot(v.rightEye) / n.dot(d);
      v.depth.at(x, y) = static_cast<std::uint16_t>(std::lround(z * 1e3));
    }
  }
  return v;
}

Pose faceAt(double yaw, double pitch, double roll, const Eigen::Vector3d& t) {
  // Frontal: x (right eye) = -x_C, y = -y_C (up), z = z_C (into the face); then turned.
  const Eigen::Matrix3d frontal = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  return makePose(turn * frontal, t);
}

double angleBetween(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace

TEST(FacePose, AFaceRolledAboutTheViewAxisIsFoundExactly) {
  // Facing the camera, only rolled: the paper's frame is the face's own (alpha in the image plane).
  const Pose truth = faceAt(0, 0, 12 * kDeg, {0.02, -0.01, 0.45});
  const View v = makeView(truth);
  auto pose = estimateFacePose(v.landmarks, v.depth, kK);
  ASSERT_TRUE(pose) << pose.error().message;
  EXPECT_LT((pose->T_C_F.translation() - truth.translation()).norm(), 1e-3);
  EXPECT_LT(angleBetween(pose->T_C_F, truth), 0.5 * kDeg);
  EXPECT_EQ(pose->samples[0], 7 * 25);
}

TEST(FacePose, ATurnedFaceGivesThePapersFrameOfItsEyes) {
  for (const auto& [yaw, pitch] : {std::pair{25.0, 0.0}, std::pair{-20.0, 15.0}, std::pair{10.0, -25.0}}) {
    const View v = makeView(faceAt(yaw * kDeg, pitch * kDeg, 5 * kDeg, {-0.03, 0.02, 0.5}));
    auto pose = estimateFacePose(v.landmarks, v.depth, kK);
    ASSERT_TRUE(pose) << pose.error().message;
    auto expected = facePoseFromEyes(v.rightEye, v.leftEye);
    ASSERT_TRUE(expected);
    EXPECT_LT((pose->rightEye - v.rightEye).norm(), 1e-3) << yaw << " " << pitch;
    EXPECT_LT((pose->leftEye - v.leftEye).norm(), 1e-3) << yaw << " " << pitch;
    EXPECT_LT((pose->T_C_F.translation() - expected->translation()).norm(), 1e-3);
    EXPECT_LT(angleBetween(pose->T_C_F, *expected), 1.5 * kDeg) << yaw << " " << pitch;
    // The paper's definition: x towards the right eye, y perpendicular to the optical axis, z = x cross y.
    const Eigen::Matrix3d R = pose->T_C_F.linear();
    EXPECT_NEAR(R.col(1).z(), 0.0, 1e-12);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_GT(R.col(2).z(), 0.5);  // into the face, away from the camera
  }
}

TEST(FacePose, AFewInvalidOrWildDepthPixelsAroundTheEyesDoNotMoveIt) {
  const Pose truth = faceAt(0, 0, 0, {0.0, 0.0, 0.4});
  View v = makeView(truth);
  auto clean = estimateFacePose(v.landmarks, v.depth, kK);
  ASSERT_TRUE(clean);
  // Holes at three of the right eye's landmarks, a wild reflection (0.25 m) at a fourth, far background at
  // the left eye's centre.
  auto paint = [&](const Eigen::Vector2d& q, std::uint16_t mm) {
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        v.depth.at(static_cast<int>(std::lround(q.x())) + dx, static_cast<int>(std::lround(q.y())) + dy) = mm;
      }
    }
  };
  for (int i = 36; i < 39; ++i) paint(v.landmarks[static_cast<std::size_t>(i)], 0);
  paint(v.landmarks[39], 250);
  Eigen::Vector2d cl = Eigen::Vector2d::Zero();
  for (int i = 42; i < 48; ++i) cl += v.landmarks[static_cast<std::size_t>(i)] / 6;
  paint(cl, 1800);
  auto noisy = estimateFacePose(v.landmarks, v.depth, kK);
  ASSERT_TRUE(noisy) << noisy.error().message;
  EXPECT_LT((noisy->T_C_F.translation() - truth.translation()).norm(), 1.5e-3);
  EXPECT_LT(angleBetween(noisy->T_C_F, truth), 1.5 * kDeg);
  EXPECT_LT(noisy->samples[0], clean->samples[0]);
}

TEST(FacePose, BadInputsGetAReason) {
  const View v = makeView(faceAt(0, 0, 0, {0, 0, 0.45}));
  Image16 empty(kK.width, kK.height);
  auto none = estimateFacePose(v.landmarks, empty, kK);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::NotFound);
  EXPECT_NE(none.error().message.find("no depth"), std::string::npos) << none.error().message;

  Landmarks2d nan = v.landmarks;
  nan[40].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(estimateFacePose(nan, v.depth, kK));
  Landmarks2d off = v.landmarks;
  off[44].y() = 1e4;
  EXPECT_FALSE(estimateFacePose(off, v.depth, kK));
  EXPECT_FALSE(estimateFacePose(v.landmarks, Image16(320, 240), kK));

  // The eyes 15 mm apart at this depth: not a face (or the depth is wrong).
  Landmarks2d squeezed = v.landmarks;
  Eigen::Vector2d mid = Eigen::Vector2d::Zero();
  for (int i = 36; i < 48; ++i) mid += v.landmarks[static_cast<std::size_t>(i)] / 12;
  for (int i = 36; i < 48; ++i) {
    squeezed[static_cast<std::size_t>(i)] = mid + 0.25 * (v.landmarks[static_cast<std::size_t>(i)] - mid);
  }
  auto small = estimateFacePose(squeezed, v.depth, kK);
  ASSERT_FALSE(small);
  EXPECT_NE(small.error().message.find("mm apart"), std::string::npos) << small.error().message;

  // Seen edge-on: both eyes on the optical axis.
  EXPECT_FALSE(facePoseFromEyes({0, 0, 0.4}, {0, 0, 0.46}));
  EXPECT_FALSE(facePoseFromEyes({0, 0, 0.4}, {0, 0, 0.4}));
}

TEST(FacePose, InTheBaseFrameThroughTheRobotAndTheHandEyeCalibration) {
  const Pose T_B_E = makePose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), {0.3, 0.1, 0.5});
  const Pose T_E_C = makePose(Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitX()).toRotationMatrix(), {0, 0.05, 0.08});
  const Pose T_C_F = faceAt(0, 0, 0, {0, 0, 0.4});
  const Pose T_B_F = faceInBase(T_B_E, T_E_C, T_C_F);
  const Eigen::Vector3d p(0.01, 0.02, 0.03);
  EXPECT_LT((T_B_F * p - T_B_E * (T_E_C * (T_C_F * p))).norm(), 1e-15);
}
