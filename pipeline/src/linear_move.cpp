#include "pipeline/linear_move.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace skinlaser {
namespace {

bool finitePose(const Pose& p) {
  return p.matrix().allFinite();
}

std::string percent(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f %%", 100 * s);
  return buffer;
}

}  // namespace

Expected<void> validateLinearMoveParams(const LinearMoveParams& p) {
  if (!(p.speed > 0) || !(p.acceleration > 0) || !(p.rotationRadius > 0) || !(p.margin > 0 && p.margin <= 1) ||
      !(p.sampleSpacing > 0) || !std::isfinite(p.speed) || !std::isfinite(p.acceleration)) {
    return makeError(ErrorCode::InvalidArgument,
                     "linear move: speed, acceleration, rotation radius and sample spacing must be positive, the "
                     "margin in (0, 1]");
  }
  return {};
}

Expected<LinearMove> planLinearMove(const Pose& from, const Pose& to, const Joints& start,
                                    const LinearMoveParams& params) {
  const LinearMoveParams& p = params;
  if (!finitePose(from) || !finitePose(to) ||
      !std::all_of(start.begin(), start.end(), [](double v) { return std::isfinite(v); })) {
    return makeError(ErrorCode::InvalidArgument, "linear move: the poses and start joints must be finite");
  }
  if (auto valid = validateLinearMoveParams(p); !valid) return tl::unexpected(valid.error());
  const Eigen::Vector3d p0 = from.translation(), p1 = to.translation();
  const Eigen::Quaterniond r0(from.linear());
  Eigen::Quaterniond r1(to.linear());
  if (r0.dot(r1) < 0) r1.coeffs() = -r1.coeffs();  // the controller turns the short way round
  LinearMove move;
  move.pathLength = std::max((p1 - p0).norm(), p.rotationRadius * r0.angularDistance(r1));
  move.end = start;
  move.speed = p.speed;
  move.acceleration = p.acceleration;
  if (move.pathLength <= 0) return move;

  const int n = std::clamp(static_cast<int>(std::ceil(move.pathLength / p.sampleSpacing)), 16, 4000);
  const double h = move.pathLength / n;
  std::vector<Joints> q(n + 1);
  q[0] = start;
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    const Pose pose = makePose(r0.slerp(s, r1).toRotationMatrix(), p0 + s * (p1 - p0));
    auto next = checkReachable(pose, q[k - 1], p.limits, p.singularity, p.dh);
    if (!next) {
      return makeError(next.error().code, "linear move: at " + percent(s) + " of the line: " + next.error().message);
    }
    for (int i = 0; i < 6; ++i) {
      // A jump of a joint between samples this close is a change of branch, not motion.
      if (std::abs((*next)[i] - q[k - 1][i]) > 0.5) {
        return makeError(ErrorCode::Unreachable, "linear move: at " + percent(s) + " of the line: joint " +
                                                     std::to_string(i + 1) + " would jump (change of branch)");
      }
    }
    q[k] = *next;
  }
  move.end = q[n];

  // Per joint: the largest |dq/ds| and |d2q/ds2| along the line.
  Joints d1{}, d2{};
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 6; ++i) d1[i] = std::max(d1[i], std::abs(q[k + 1][i] - q[k][i]) / h);
  }
  for (int k = 1; k < n; ++k) {
    for (int i = 0; i < 6; ++i) d2[i] = std::max(d2[i], std::abs(q[k + 1][i] - 2 * q[k][i] + q[k - 1][i]) / (h * h));
  }
  double v = p.speed;
  for (int i = 0; i < 6; ++i) {
    const double speedLimit = p.margin * p.limits.speed[i], accelLimit = p.margin * p.limits.acceleration[i];
    if (d1[i] > 0) v = std::min(v, speedLimit / d1[i]);
    // Half the acceleration budget at most goes to the path's curvature in joint space.
    if (d2[i] > 0) v = std::min(v, std::sqrt(0.5 * accelLimit / d2[i]));
  }
  double a = p.acceleration;
  for (int i = 0; i < 6; ++i) {
    const double accelLimit = p.margin * p.limits.acceleration[i];
    if (d1[i] > 0) a = std::min(a, (accelLimit - d2[i] * v * v) / d1[i]);
  }
  move.speed = v;
  move.acceleration = a;
  for (int i = 0; i < 6; ++i) {
    move.peakJointSpeed = std::max(move.peakJointSpeed, d1[i] * v);
    move.peakJointAcceleration = std::max(move.peakJointAcceleration, d2[i] * v * v + d1[i] * a);
  }
  return move;
}

}  // namespace skinlaser
