#pragma once
// Synthetic skin for the planning tests: surface points with normals, and a flat square patch sampled on a
// regular grid with the area each point stands for.
#include <cmath>
#include <vector>

#include "pipeline/cloud.hpp"

namespace skinlaser::test {

inline SurfacePoint surfacePoint(const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
  SurfacePoint p;
  p.x = x.cast<float>();
  p.n = n.normalized().cast<float>();
  return p;
}

struct Patch {
  std::vector<SurfacePoint> points;
  std::vector<double> areas;  ///< m^2 per point
};

/// [0, side]^2 in z = 0, normals +z, sampled at the centres of a `step` grid (each point stands for step^2).
inline Patch flatPatch(double side, double step) {
  Patch p;
  const int n = static_cast<int>(std::lround(side / step));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      p.points.push_back(surfacePoint({(i + 0.5) * step, (j + 0.5) * step, 0.0}, Eigen::Vector3d::UnitZ()));
      p.areas.push_back(step * step);
    }
  }
  return p;
}

}  // namespace skinlaser::test
