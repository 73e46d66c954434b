// The default cell's geometry works for the UR5: every camera viewpoint a scan uses around the seated
// patient's face, and every laser pose over the face region, has an inverse-kinematics solution inside
// the joint limits and away from singularities.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "pipeline/cell_config.hpp"
#include "pipeline/ur5_kinematics.hpp"

using namespace skinlaser;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// A pose in F looking at F's origin from `distance` along F's z axis turned by `yaw` about F's y axis and
/// `pitch` about F's x axis; its z axis points at the face (camera or beam), x along the face's -x.
Pose lookingAtFace(double yaw, double pitch, double distance) {
  const Eigen::Matrix3d turn =
      (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Matrix3d R;
  R.col(2) = -(turn * Eigen::Vector3d::UnitZ());
  R.col(0) = -(turn * Eigen::Vector3d::UnitX());
  R.col(1) = R.col(2).cross(R.col(0));
  return makePose(R, turn * Eigen::Vector3d(0, 0, distance));
}

Joints home() {
  return {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
}

}  // namespace

TEST(CellLayout, ScanViewpointsAroundTheFaceAreReachable) {
  const CellConfig c = defaultCellConfig();
  int checked = 0, rolled = 0;
  for (double yaw : {-40.0, -20.0, 0.0, 20.0, 40.0}) {
    for (double pitch : {-25.0, 0.0, 25.0}) {
      for (double distance : {0.35, 0.40, 0.45}) {
        // The camera may roll about its optical axis by up to 30 degrees to keep the wrist off a singularity.
        std::string why;
        bool reachable = false;
        for (double roll : {0.0, 15.0, -15.0, 30.0, -30.0}) {
          const Pose T_H_C =
              lookingAtFace(yaw * kDeg, pitch * kDeg, distance) * makePose(rotZ(roll * kDeg), Eigen::Vector3d::Zero());
          const Pose T_B_E = c.sim.T_B_H * T_H_C * c.endEffector.T_E_C.inverse();
          auto q = findReachable(T_B_E, home());
          if (q) {
            reachable = true;
            if (roll != 0.0) ++rolled;
            break;
          }
          if (why.empty()) why = q.error().message;
        }
        EXPECT_TRUE(reachable) << "camera at yaw " << yaw << " pitch " << pitch << " distance " << distance << ": "
                               << why;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 45);
  EXPECT_LE(rolled, 3) << "viewpoints that need a roll about the optical axis";
}

TEST(CellLayout, FrontalViewpointAtTheCamerasMinimumRangeNeedsNoRoll) {
  const CellConfig c = defaultCellConfig();
  for (double distance : {c.camera.depthMin, 0.4, 0.45}) {
    const Pose T_B_E = c.sim.T_B_H * lookingAtFace(0, 0, distance) * c.endEffector.T_E_C.inverse();
    auto q = checkReachable(T_B_E, home());
    EXPECT_TRUE(q) << distance << " m: " << q.error().message;
  }
}

TEST(CellLayout, LaserPosesOverTheFaceAreReachable) {
  const CellConfig c = defaultCellConfig();
  // Focal point on a 12 x 16 cm patch of the face, beam into the skin tilted up to 40 degrees as on the
  // cheeks and the nose's sides.
  for (double x = -0.06; x <= 0.0601; x += 0.03) {
    for (double y = -0.10; y <= 0.0601; y += 0.04) {
      for (double tilt : {-40.0, 0.0, 40.0}) {
        for (double nod : {-30.0, 0.0, 30.0}) {
          Pose T_H_L = lookingAtFace(tilt * kDeg, nod * kDeg, 0.0);
          T_H_L.translation() = Eigen::Vector3d(x, y, 0.0);
          const Pose T_B_E = c.sim.T_B_H * T_H_L * c.endEffector.T_E_L.inverse();
          auto q = checkReachable(T_B_E, home());
          EXPECT_TRUE(q) << "focal point (" << x << ", " << y << ") m tilt " << tilt << " nod " << nod << ": "
                         << q.error().message;
        }
      }
    }
  }
}
