#pragma once
// Pinhole intrinsics K of a camera (pixels). Image coordinates: u right, v down, origin at the
// top-left pixel's corner; camera frame C: x right, y down, z forward (optical axis).
#include <Eigen/Core>

namespace skinlaser {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 570.0;
  double fy = 570.0;
  double cx = 320.0;
  double cy = 240.0;

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  /// Projects a point in the camera frame; z must be > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
  /// Back-projects pixel (u, v) at depth z (metres along the optical axis).
  Eigen::Vector3d backProject(double u, double v, double z) const { return {(u - cx) / fx * z, (v - cy) / fy * z, z}; }
  bool valid() const { return width > 0 && height > 0 && fx > 0 && fy > 0; }
};

}  // namespace skinlaser
