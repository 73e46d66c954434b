#pragma once
// Distance along a smooth surface between two nearby points with their normals: the chord stretched to
// the arc of the circle through both points that meets the normals' angle theta,
//   d = chord * (theta / 2) / sin(theta / 2),
// exact on a sphere or a cylinder cross-section and equal to the chord on a plane.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace skinlaser {

inline double surfaceDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& n1, const Eigen::Vector3d& p2,
                              const Eigen::Vector3d& n2) {
  const double chord = (p2 - p1).norm();
  const double c = std::clamp(n1.dot(n2) / std::max(1e-12, n1.norm() * n2.norm()), -1.0, 1.0);
  const double half = 0.5 * std::acos(c);
  if (half < 1e-6) return chord;
  return chord * half / std::sin(half);
}

}  // namespace skinlaser
