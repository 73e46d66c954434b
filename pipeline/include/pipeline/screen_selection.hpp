#pragma once
// Points of a cloud inside a polygon drawn on the screen: the operator's lasso (delete noisy points) and
// the custom treatment region. The polygon is in pixels of the view it was drawn in (x right, y down,
// origin at the top-left corner), with that view's OpenGL matrices (world -> eye, eye -> clip); every
// point is projected with them and tested by ray casting (insidePolygon, as the face regions are). Points
// behind the eye or outside the depth range are never selected. With visibleOnly, a point hidden behind
// the surface nearest to the eye in its few-pixel cell is left out (the same z-buffer rule as the
// segmentation's hidden-point test). Pure: no GL.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

struct ScreenView {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< world -> eye (OpenGL: the eye looks along -z)
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< eye -> clip
  int width = 1280;                                          ///< px
  int height = 800;                                          ///< px
};

/// The OpenGL view of a pinhole camera: K's focal lengths and principal point, pose T_W_C (camera z
/// forward, y down, as the scan's frontal view), depth range [nearPlane, farPlane] metres.
ScreenView screenViewFromCamera(const CameraIntrinsics& intrinsics, const Pose& T_W_C, double nearPlane = 0.05,
                                double farPlane = 5.0);

struct ScreenPoint {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< x right, y down, from the top-left corner
  double depth = 0;                                 ///< m along the eye's viewing direction
  bool inFront = false;                             ///< in front of the eye and within the depth range
};

ScreenPoint projectToScreen(const ScreenView& view, const Eigen::Vector3d& x);

struct ScreenSelectionParams {
  bool visibleOnly = false;
  int depthCell = 3;              ///< px, the z-buffer cell of the visibility test
  double depthTolerance = 0.004;  ///< m
};

/// 1 for each point inside the polygon (3 or more finite vertices), 0 otherwise (and for non-finite
/// points). Fails on a degenerate polygon or view.
Expected<std::vector<std::uint8_t>> selectInPolygon(std::span<const SurfacePoint> points,
                                                    std::span<const Eigen::Vector2d> polygon, const ScreenView& view,
                                                    const ScreenSelectionParams& params = {});

}  // namespace skinlaser
