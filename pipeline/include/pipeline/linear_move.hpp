#pragma once
// A straight tool move (UR movel) checked in joint space before it is sent. The controller interpolates
// the position linearly and the orientation by slerp over a path of length L = max(|dp|, r * angle) and
// runs a trapezoid of tool speed v and acceleration a along it. Near a wrist singularity a few millimetres
// of tool motion can need fast wrist joints, and the controller then stops the robot (a protective stop
// for a joint speed or acceleration over its limit). This samples the line, follows the inverse
// kinematics along it from the start joints (as the controller does, without a branch change), and
// returns the highest v <= the requested speed and a <= the requested acceleration that keep every joint
// inside `margin` times its limits:
//   joint speed  |dq_i/ds| v                  <= margin * speed_i
//   joint accel  |d2q_i/ds2| v^2 + |dq_i/ds| a <= margin * acceleration_i
// A line that leaves the reach, crosses a joint limit or comes closer to a singularity than the margins
// is refused, naming where along it (no speed makes it safe).
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser {

/// m: the path length a UR controller's movel gives one radian of tool rotation (the simulated controller
/// moves by it too).
inline constexpr double kMoveLRotationRadius = 0.1;

struct LinearMoveParams {
  double speed = 0.04;                           ///< m/s, the requested tool speed
  double acceleration = 0.5;                     ///< m/s^2, the requested tool acceleration
  double rotationRadius = kMoveLRotationRadius;  ///< m, the path length of one radian of tool rotation
  double margin = 0.8;                           ///< fraction of each joint limit the move may use
  double sampleSpacing = 0.25e-3;                ///< m of path between the checked samples (at least 16 samples)
  JointLimits limits;
  SingularityMargins singularity{0.02, 0.02, 0.005};  ///< a line may pass closer than a shot pose may sit
  DhParams dh = DhParams::ur5();
};

struct LinearMove {
  double speed = 0;                  ///< m/s to send (<= the requested)
  double acceleration = 0;           ///< m/s^2 to send (<= the requested)
  double pathLength = 0;             ///< m, max(|dp|, r * angle)
  Joints end{};                      ///< the joints at the end of the line, followed from the start
  double peakJointSpeed = 0;         ///< rad/s, the fastest joint at the returned speed
  double peakJointAcceleration = 0;  ///< rad/s^2, bound for the returned speed and acceleration
};

/// Refuses (InvalidArgument) what planLinearMove cannot plan with: a speed or acceleration that is not positive
/// and finite, a rotation radius or sample spacing that is not positive, a margin outside (0, 1].
Expected<void> validateLinearMoveParams(const LinearMoveParams& params);

/// `from`, `to`: flange (tool) poses in the base frame; `start`: the joints at `from`.
Expected<LinearMove> planLinearMove(const Pose& from, const Pose& to, const Joints& start,
                                    const LinearMoveParams& params = {});

}  // namespace skinlaser
