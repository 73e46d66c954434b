#include "pipeline/tool_pose.hpp"

#include <cmath>
#include <numbers>

namespace skinlaser {

Expected<ShotToolPose> toolPoseForShot(const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
                                       const ToolPoseParams& params) {
  if (!position.allFinite() || !normal.allFinite()) {
    return makeError(ErrorCode::InvalidArgument, "tool pose: the shot position or normal is not finite");
  }
  if (!std::isfinite(params.standoff)) return makeError(ErrorCode::InvalidArgument, "tool pose: standoff not finite");
  if (normal.norm() < 1e-9) return makeError(ErrorCode::InvalidArgument, "tool pose: the shot has no normal");
  const Eigen::Vector3d gamma = -normal.normalized();
  const double minSine = std::sin(5.0 * std::numbers::pi / 180.0);
  Eigen::Vector3d alpha = params.referenceAxis.normalized().cross(gamma);
  if (alpha.norm() < minSine) alpha = params.fallbackAxis.normalized().cross(gamma);
  if (alpha.norm() < 1e-9) return makeError(ErrorCode::InvalidArgument, "tool pose: degenerate reference axes");
  alpha.normalize();
  const Eigen::Vector3d beta = gamma.cross(alpha);
  Eigen::Matrix3d R;
  R << alpha, beta, gamma;
  ShotToolPose out;
  out.T_B_L = makePose(R, position + params.standoff * normal.normalized());
  out.T_B_E = out.T_B_L * params.T_E_L.inverse();
  out.ur = toUrPose(out.T_B_E);
  return out;
}

}  // namespace skinlaser
