#pragma once
// UR5 kinematics with standard Denavit-Hartenberg parameters: forward kinematics of the tool flange E in the
// base B, the geometric Jacobian, the closed-form inverse (up to 8 solutions), singularity distances and a
// reachability check that names why a pose cannot be used. Joint angles in radians, lengths in metres.
#include <Eigen/Core>
#include <array>
#include <numbers>
#include <optional>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

using Joints = std::array<double, 6>;  ///< joint angles q1..q6 (base, shoulder, elbow, wrist 1..3), rad

/// Standard DH: A_i = Rz(q_i + thetaOffset_i) Tz(d_i) Tx(a_i) Rx(alpha_i); T_B_E = A_1 ... A_6.
struct DhParams {
  std::array<double, 6> a{};
  std::array<double, 6> d{};
  std::array<double, 6> alpha{};
  std::array<double, 6> thetaOffset{};  ///< zero for a nominal UR5; calibrated controllers report offsets

  /// Nominal UR5 (CB3) values from UR's published DH table.
  static DhParams ur5();
};

/// Joint limits of the arm. UR5: every joint +-360 deg, 180 deg/s. UR publishes no joint acceleration limit
/// for the CB3 UR5; 15 rad/s^2 is this project's choice (well under ur_rtde's 40 rad/s^2 range check, and
/// enough to reach full speed in about 0.2 s).
struct JointLimits {
  Joints positionMin{-2 * std::numbers::pi, -2 * std::numbers::pi, -2 * std::numbers::pi,
                     -2 * std::numbers::pi, -2 * std::numbers::pi, -2 * std::numbers::pi};
  Joints positionMax{2 * std::numbers::pi, 2 * std::numbers::pi, 2 * std::numbers::pi,
                     2 * std::numbers::pi, 2 * std::numbers::pi, 2 * std::numbers::pi};
  Joints speed{std::numbers::pi, std::numbers::pi, std::numbers::pi,
               std::numbers::pi, std::numbers::pi, std::numbers::pi};  ///< rad/s
  Joints acceleration{15.0, 15.0, 15.0, 15.0, 15.0, 15.0};             ///< rad/s^2
};

/// Pose of the flange E in the base B.
Pose forwardKinematics(const Joints& q, const DhParams& dh = DhParams::ur5());

/// Frames of the 7 DH frames: [0] = base (identity), [i] = T_B_i after joint i, [6] = T_B_E.
std::array<Pose, 7> jointFrames(const Joints& q, const DhParams& dh = DhParams::ur5());

/// Geometric Jacobian at the flange origin in the base frame: [v; w] = J * qd (v linear, w angular).
Eigen::Matrix<double, 6, 6> jacobian(const Joints& q, const DhParams& dh = DhParams::ur5());

/// All inverse-kinematics solutions of T_B_E (at most 8: shoulder left/right x wrist up/down x elbow up/down).
/// Each joint is wrapped onto the 2*pi branch nearest `seed` inside [-2*pi, 2*pi]. At a wrist singularity
/// (sin q5 = 0) q6 is taken from the seed and q4 absorbs the rest. Empty when the pose is out of reach or
/// not finite. Sorted nearest-to-seed first (Euclidean joint distance). The closed form assumes the UR
/// structure (alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], a1 = a4 = a5 = a6 = 0); a, d and theta offsets may vary.
std::vector<Joints> inverseKinematics(const Pose& T_B_E, const Joints& seed, const DhParams& dh = DhParams::ur5());

/// The solution nearest `seed`, or nullopt when the pose is out of reach.
std::optional<Joints> closestIkSolution(const Pose& T_B_E, const Joints& seed, const DhParams& dh = DhParams::ur5());

/// Distances from the three UR singularities and the manipulability, all >= 0 (0 = singular).
struct SingularityMeasure {
  double wrist = 0;           ///< |sin q5|: axes of joints 4 and 6 aligned at 0
  double elbow = 0;           ///< |sin q3|: arm fully stretched or folded at 0
  double shoulder = 0;        ///< m, distance of the wrist point from the plane of joint axes 1 and 2
  double manipulability = 0;  ///< |det J| = sqrt(det(J J^T))
};
SingularityMeasure singularityMeasure(const Joints& q, const DhParams& dh = DhParams::ur5());
/// The same without the manipulability (left 0): the three distances in closed form (the UR structure, as
/// inverseKinematics assumes), for checks on every sample of a path.
SingularityMeasure singularityDistances(const Joints& q, const DhParams& dh = DhParams::ur5());

/// How close to a singularity a reachable pose may be and still be accepted.
struct SingularityMargins {
  double wrist = 0.087;    ///< |sin q5| >= sin(5 deg)
  double elbow = 0.087;    ///< |sin q3| >= sin(5 deg)
  double shoulder = 0.02;  ///< m
};

/// The solution nearest `seed` if it is usable (inside the joint limits and clear of the singularities): the
/// check for a pose on a continuous path, where the arm must not change branch. Errors (ErrorCode::Unreachable unless
/// the pose is not finite, which is InvalidArgument) start with one of: "out of reach", "joint limit", "wrist
/// singularity", "elbow singularity", "shoulder singularity", followed by the numbers that decided it.
Expected<Joints> checkReachable(const Pose& T_B_E, const Joints& seed, const JointLimits& limits = {},
                                const SingularityMargins& margins = {}, const DhParams& dh = DhParams::ur5());
/// The usable solution nearest `seed` on any branch (for a point-to-point target such as a scan viewpoint,
/// reached with a joint move); the error, as checkReachable's, says "in every solution" for singularities.
Expected<Joints> findReachable(const Pose& T_B_E, const Joints& seed, const JointLimits& limits = {},
                               const SingularityMargins& margins = {}, const DhParams& dh = DhParams::ur5());

/// Angle wrapped to (-pi, pi].
double wrapToPi(double angle);

}  // namespace skinlaser
