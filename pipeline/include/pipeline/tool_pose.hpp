#pragma once
// The tool pose for one laser shot (paper section IV-B). The beam axis gamma points into the skin, along the
// inward surface normal; alpha = beta_B x gamma with beta_B the base's y axis, beta = gamma x alpha. Where
// gamma is (nearly) parallel to beta_B that cross product vanishes and the base's z axis takes beta_B's
// place (only the roll about the beam changes, which the laser does not care about). The focal point
// (laser TCP L) sits `standoff` out from the skin along the normal; the flange pose follows from T_E_L.
#include <Eigen/Core>

#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser {

struct ToolPoseParams {
  double standoff = 0.0;                                     ///< m, focal point above the skin along the normal
  Pose T_E_L = Pose::Identity();                             ///< laser TCP in the flange (EndEffectorConfig::T_E_L)
  Eigen::Vector3d referenceAxis = Eigen::Vector3d::UnitY();  ///< beta_B, in B
  Eigen::Vector3d fallbackAxis = Eigen::Vector3d::UnitZ();   ///< used when gamma is within 5 degrees of beta_B
};

struct ShotToolPose {
  Pose T_B_L = Pose::Identity();  ///< laser focal frame: z (gamma) into the skin
  Pose T_B_E = Pose::Identity();  ///< flange, the pose the robot is commanded to
  UrPose ur;                      ///< T_B_E as a UR pose vector [x y z rx ry rz]
};

/// `position` on the skin and `normal` out of it, both in B. Fails on non-finite input or a zero normal.
Expected<ShotToolPose> toolPoseForShot(const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                                       const ToolPoseParams& params);

}  // namespace skinlaser
