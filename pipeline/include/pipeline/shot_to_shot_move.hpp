#pragma once
// The straight moves of a treatment and what they are checked against (treatment_motion.hpp plans the
// whole motion with them; the shot plan, shot_plan.hpp, checks each move from shot to shot with them
// before it accepts a shot's pose).
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/linear_move.hpp"
#include "pipeline/transform.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser {

struct TreatmentMotionParams {
  double approachDistance = 0.05;      ///< m along the outward normal before the first and after the last shot
  double toolSpeed = 0.04;             ///< m/s between shots at most (spot * repetition rate)
  double toolAcceleration = 0.5;       ///< m/s^2
  double jointSpeed = 1.0;             ///< rad/s of the joint moves (approach, hops, return)
  double jointAcceleration = 1.5;      ///< rad/s^2
  LinearMoveParams line;               ///< limits, margins and sampling of each straight move (speeds set per move)
  Pose T_E_L = Pose::Identity();       ///< the laser's focal frame in the flange (EndEffectorConfig::T_E_L)
  double focalTolerance = 0.5e-3;      ///< m the focal point may leave the chord between two shots
  SingularityMargins approachMargins;  ///< for the approach poses, as for a shot pose
  SingularityMargins targetMargins;    ///< for every straight move's target, as the driver checks it (UrRobot::moveL)
};

/// Refuses (InvalidArgument, saying which) tool or joint speeds and accelerations that are not positive and
/// finite, a negative approach distance, a focal tolerance that is not positive, straight-move parameters
/// validateLinearMoveParams refuses (rotation radius, sample spacing, margin) and a laser frame that is not finite.
Expected<void> validateMotionParams(const TreatmentMotionParams& params);

/// One straight move of the tool: its target flange pose and the move checked along the line to it.
struct LinearPiece {
  Pose to = Pose::Identity();
  LinearMove move;
};

/// A straight move (linear_move.hpp) at `speed` whose target also clears `targetMargins`, as the driver
/// checks every movel target (UrRobot::moveL).
Expected<LinearPiece> planCheckedLine(const Pose& from, const Pose& to, const Joints& start, double speed,
                                      const TreatmentMotionParams& params);

/// The move from one shot's flange pose (at joints `start`) to the next one's, as the treatment makes it:
/// the focal point on the chord, split into pieces where the tool turns, every piece followed in joint
/// space from the end of the one before and its target clear of `targetMargins`. Fails where no speed
/// makes it safe (a singularity, a joint limit, a change of branch), naming the piece; the treatment then
/// hops, and the shot plan (shot_plan.hpp) tilts a beam to avoid that.
Expected<std::vector<LinearPiece>> planShotToShot(const Pose& from, const Pose& to, const Joints& start,
                                                  const TreatmentMotionParams& params);

}  // namespace skinlaser
