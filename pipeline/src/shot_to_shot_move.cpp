#include "pipeline/shot_to_shot_move.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

namespace skinlaser {

Expected<void> validateMotionParams(const TreatmentMotionParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(p.toolSpeed) || !positive(p.toolAcceleration))
    return makeError(ErrorCode::InvalidArgument, "motion: the tool speed and acceleration must be positive");
  if (!positive(p.jointSpeed) || !positive(p.jointAcceleration))
    return makeError(ErrorCode::InvalidArgument, "motion: the joint speed and acceleration must be positive");
  if (!std::isfinite(p.approachDistance) || p.approachDistance < 0)
    return makeError(ErrorCode::InvalidArgument, "motion: the approach distance must be >= 0");
  if (!positive(p.focalTolerance))
    return makeError(ErrorCode::InvalidArgument, "motion: the focal tolerance must be positive");
  // The straight moves as planCheckedLine plans them.
  LinearMoveParams line = p.line;
  line.speed = p.toolSpeed;
  line.acceleration = p.toolAcceleration;
  if (auto valid = validateLinearMoveParams(line); !valid)
    return makeError(ErrorCode::InvalidArgument, "motion: " + valid.error().message);
  if (!p.T_E_L.matrix().allFinite())
    return makeError(ErrorCode::InvalidArgument, "motion: the laser frame T_E_L is not finite");
  return {};
}

Expected<LinearPiece> planCheckedLine(const Pose& from, const Pose& to, const Joints& start, double speed,
                                      const TreatmentMotionParams& params) {
  LinearMoveParams lp = params.line;
  lp.speed = speed;
  lp.acceleration = params.toolAcceleration;
  auto move = planLinearMove(from, to, start, lp);
  if (!move) return tl::unexpected(move.error());
  // The line may pass nearer a singularity than its target may sit: the driver checks each target
  // before it sends movel.
  if (auto target = checkReachable(to, move->end, lp.limits, params.targetMargins, lp.dh); !target)
    return makeError(target.error().code, "target: " + target.error().message);
  return LinearPiece{to, *move};
}

Expected<std::vector<LinearPiece>> planShotToShot(const Pose& from, const Pose& to, const Joints& start,
                                                  const TreatmentMotionParams& params) {
  const Eigen::Vector3d pL = params.T_E_L.translation();
  const Eigen::Quaterniond ra(from.linear());
  Eigen::Quaterniond rb(to.linear());
  if (ra.dot(rb) < 0) rb.coeffs() = -rb.coeffs();
  // The turn, about an axis fixed in the flange (slerp): the focal point swings on a circle round that
  // axis, as far out as its distance from the axis (none for a turn about the beam itself).
  const Eigen::AngleAxisd turn(ra.conjugate() * rb);
  const double theta = turn.angle(), swing = pL.cross(turn.axis()).norm();
  int pieces = 1;
  if (swing > params.focalTolerance && theta > 0) {
    const double perPiece = 2 * std::acos(1 - params.focalTolerance / swing);
    pieces = std::clamp(static_cast<int>(std::ceil(theta / perPiece)), 1, 64);
  }
  const Eigen::Vector3d fa = from * pL, fb = to * pL;
  std::vector<LinearPiece> out;
  Pose a = from;
  Joints q = start;
  for (int k = 1; k <= pieces; ++k) {
    Pose b = to;
    if (k < pieces) {
      const double t = static_cast<double>(k) / pieces;
      const Eigen::Matrix3d R = ra.slerp(t, rb).toRotationMatrix();
      b = makePose(R, fa + t * (fb - fa) - R * pL);
    }
    auto piece = planCheckedLine(a, b, q, params.toolSpeed, params);
    if (!piece) {
      if (pieces == 1) return tl::unexpected(piece.error());
      return makeError(piece.error().code,
                       "piece " + std::to_string(k) + " of " + std::to_string(pieces) + ": " + piece.error().message);
    }
    q = piece->move.end;
    out.push_back(std::move(*piece));
    a = b;
  }
  return out;
}

}  // namespace skinlaser
