#pragma once
// The paper's S-path planner (section IV-A), with what its peers get wrong mended: the region's points,
// seen in the camera frame C of T_B_C, are binned into strips across the path direction (horizontal paths
// when the region is wider than tall, as on the forehead; vertical ones on the nose); an averaging kernel
// k_avg steps along each strip and every path point is the mean position and the normalised mean normal of
// the points inside it; strips are visited back and forth (boustrophedon).
//  - Strip width from the strip's cumulative normal: o_x is the tilt of its projection on the camera's
//    yz-plane from the viewing axis, and the strip spans spot * cos(o_x) in the image plane, i.e. one spot
//    along the surface (the paper's d_s = spot / cos(o_x) is the surface length of a projected spot-wide
//    strip; its eq. 5 as printed is identically 90 degrees, the vectors it multiplies being orthogonal).
//    The kernel steps likewise along the strip, from the tilt about the other axis.
//  - The first strip and the first kernel lie half a spot inside the region; the last partial strip and
//    the last partial kernel are kept; a kernel over a hole or a concave notch is skipped and the strip
//    goes on behind it (no line is skipped).
#include <Eigen/Core>
#include <span>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

enum class PathDirection { Auto, Horizontal, Vertical };

struct PaperSPathParams {
  double spotDiameter = 0.004;    ///< m
  Pose T_B_C = Pose::Identity();  ///< the camera the region is seen from (z forward, y down)
  PathDirection direction = PathDirection::Auto;
  int minKernelPoints = 3;  ///< fewer points in a kernel: no path point there
};

struct PathPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in B
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, out of the skin
};

struct PaperSPath {
  std::vector<std::vector<PathPoint>> strips;  ///< in visiting order, each in its direction of travel
  bool horizontal = true;                      ///< paths along the camera's x axis
  std::vector<double> stripTilt;               ///< rad, o_x of each strip
  std::size_t skippedKernels = 0;              ///< kernel positions over holes / notches
};

/// Fails on an empty region, non-finite points or normals, or a region smaller than one spot.
Expected<PaperSPath> planPaperSPath(std::span<const SurfacePoint> region, const PaperSPathParams& params);

}  // namespace skinlaser
