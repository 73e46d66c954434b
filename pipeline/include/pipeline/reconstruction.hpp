#pragma once
// The multi-view reconstruction of the face (paper section III-A): every view's cloud, in the base frame
// by the robot's pose at its capture, is registered to the first (frontal) view together with the views
// already registered that are nearer to it than the frontal one (nearest the frontal view first, so a view
// 40 degrees round the head also meets its 20 degree neighbour): point-to-plane ICP on the 2 mm voxel
// grids, then colored ICP coarse to fine from there; a correction beyond the guard is refused and the
// robot's pose kept (reported). The views are then fused: normals per view facing its camera, the
// 2 mm voxel grid, each voxel point moved onto the plane of all views' points around it (the voxel
// centroids of a noisy surface are biased where it crosses a voxel boundary), statistical outlier removal.
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/cloud_filters.hpp"
#include "pipeline/error.hpp"
#include "pipeline/registration.hpp"

namespace skinlaser {

struct ViewCloud {
  Cloud cloud;                                       ///< in B by the robot's pose, with colours
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();  ///< the camera's centre in B (normals face it)
};

struct ReconstructionParams {
  PointToPlaneParams icp{0.01, {1e-6, 1e-6, 30}};
  ColoredIcpParams colored;
  RegistrationGuard guard;
  double voxel = 0.002;        ///< m, the fused cloud's grid
  double planeRadius = 0.002;  ///< m, each voxel point onto the plane of all views' points this near
  NormalParams normals{0.005, 5};
  /// 3 deviations, not 2: the few points a view measures on skin it sees steeply (a step in front of the
  /// ear) lie sparse, and at 2 deviations they went as outliers and left a hole.
  OutlierParams outliers{20, 3.0};
};

struct ViewRegistration {
  Pose correction = Pose::Identity();  ///< applied to the view's cloud in B
  RegistrationResult geometric, colored;
  std::string kept;  ///< non-empty: why the robot's pose (or the geometric result) was kept
};

struct Reconstruction {
  Cloud cloud;                          ///< x, n, c in B
  std::vector<ViewRegistration> views;  ///< one per input view (the first: identity)
};

/// Errors: no view, a view without colour or without a finite point, a fused cloud left empty.
Expected<Reconstruction> reconstructFace(std::span<const ViewCloud> views, const ReconstructionParams& params = {});

}  // namespace skinlaser
