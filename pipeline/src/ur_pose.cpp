#include "pipeline/ur_pose.hpp"

#include <algorithm>
#include <cmath>

namespace skinlaser {

Eigen::Vector3d rotationVectorFromMatrix(const Eigen::Matrix3d& R) {
  // vee(R - R^T)/2 = sin(theta) * axis; the paper's u is twice this vector.
  const Eigen::Vector3d s = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double sinTheta = s.norm();
  const double cosTheta = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  const double theta = std::atan2(sinTheta, cosTheta);

  if (theta < 1e-4) {
    // theta / sin(theta) = 1 + theta^2 / 6 + O(theta^4)
    return s * (1.0 + theta * theta / 6.0);
  }
  if (theta < M_PI - 1e-3) {
    return s * (theta / sinTheta);
  }
  // Near pi the skew part vanishes; the axis comes from the symmetric part:
  // (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) a a^T.
  const Eigen::Matrix3d B = (0.5 * (R + R.transpose()) - cosTheta * Eigen::Matrix3d::Identity()) / (1.0 - cosTheta);
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  axis.normalize();
  if (axis.dot(s) < 0) axis = -axis;
  return axis * theta;
}

Eigen::Matrix3d matrixFromRotationVector(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  Eigen::Matrix3d K;
  K << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  double a, b;  // R = I + a K + b K^2 with K = [r]x (unnormalised)
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / (theta * theta);
  }
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

UrPose toUrPose(const Pose& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d r = rotationVectorFromMatrix(T.linear());
  return UrPose{{t.x(), t.y(), t.z(), r.x(), r.y(), r.z()}};
}

Pose fromUrPose(const UrPose& p) {
  return makePose(matrixFromRotationVector(p.rotationVector()), p.position());
}

}  // namespace skinlaser
