#pragma once
// Aligning one view's cloud (source) to another's (target), both in the base frame, starting from the
// robot's poses (paper section III-A): point-to-plane ICP (Low 2004; PCL's), then colored ICP (Park, Zhou
// and Koltun 2017; on Eigen and the project's k-d tree), coarse to fine. Figures as Open3D reports them:
// fitness = inlier correspondences / source points, rmse over the inliers. The result maps the source
// onto the target: x_target = T * x_source.
//
// Colored ICP (per level, on clouds voxel-downsampled to the level's size with normals from twice that
// radius): each target point p carries the gradient d_p of its intensity C = (r + g + b) / 3 in its
// tangent plane, least squares over its neighbours within the level's radius (at least four, otherwise no
// colour term there); a correspondence (s, p) adds the residuals
//   sqrt(lambda)     (s - p) . n_p                               (geometric, point-to-plane)
//   sqrt(1 - lambda) (C(p) + d_p . (s - p) - C(s))               (photometric)
// and each Gauss-Newton step solves for the twist of the source. A level stops when fitness and rmse
// change by less than relativeFitness and relativeRmse (Open3D's names; like Open3D, the changes
// themselves, not relative ones) or after its iteration budget. Point-to-plane ICP stops when PCL's
// relative MSE change falls below the same rmse change at the starting rmse (2 drmse / rmse).
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

struct RegistrationResult {
  Pose T = Pose::Identity();  ///< target <- source
  double fitness = 0;         ///< inlier correspondences / source points
  double rmse = 0;            ///< m, over the inliers
  std::size_t correspondences = 0;
  int iterations = 0;
};

struct IcpCriteria {
  double relativeFitness = 1e-6;
  double relativeRmse = 1e-6;
  int maxIterations = 30;
};

struct PointToPlaneParams {
  double maxCorrespondence = 0.01;  ///< m
  IcpCriteria criteria;
};

/// `target` needs normals. Errors: an empty cloud, no target normals, fewer than 10 correspondences at the
/// start (the initial pose is too far off).
Expected<RegistrationResult> pointToPlaneIcp(const Cloud& source, const Cloud& target, const Pose& initial,
                                             const PointToPlaneParams& params = {});

struct ColoredIcpLevel {
  double voxel = 0.002;  ///< m: both clouds downsampled to this; correspondences within 1.5 x it
  int maxIterations = 14;
};

struct ColoredIcpParams {
  std::vector<ColoredIcpLevel> levels{{0.008, 50}, {0.004, 30}, {0.002, 14}};
  double lambdaGeometric = 0.968;  ///< Open3D's default weight of the geometric term
  double relativeFitness = 1e-6;
  double relativeRmse = 1e-6;
  int minGradientNeighbours = 4;  ///< fewer: the point's colour gradient is not fitted (no colour term)
};

/// Errors: an empty cloud, no colours, too few correspondences at a level (fewer than 10).
Expected<RegistrationResult> coloredIcp(const Cloud& source, const Cloud& target, const Pose& initial,
                                        const ColoredIcpParams& params = {});

/// How far a registration may move a view from where the robot says it was. A camera pose 5 mm and 3 deg
/// off moves the face 0.4 m away by about 25 mm: the bounds leave room for that, not for a wrong minimum.
struct RegistrationGuard {
  double maxTranslation = 0.04;  ///< m, at the view's centroid
  double maxRotation = 0.14;     ///< rad (8 deg)
  double minFitness = 0.3;
};

/// The correction T * initial^-1 moves `pivot` (the view's centroid, in the target's frame) within the
/// guard, turns within it, and the fitness is high enough; otherwise an error saying which bound failed
/// (the caller keeps the robot's pose and reports it).
Expected<void> checkRegistration(const RegistrationResult& result, const Pose& initial, const Eigen::Vector3d& pivot,
                                 const RegistrationGuard& guard);

}  // namespace skinlaser
