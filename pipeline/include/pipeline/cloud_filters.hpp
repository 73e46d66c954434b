#pragma once
// The reconstruction's clean-up steps on a cloud (PCL inside; paper section III-A): normals from the
// neighbours within a radius, turned to face the viewpoints that saw the surface (outward, towards the
// camera); statistical outlier removal; the 2 mm voxel grid (positions, normals and colours averaged per
// voxel). Points with a non-finite position are dropped by every step (the results are unorganized).
#include <Eigen/Core>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser {

struct NormalParams {
  double radius = 0.006;  ///< m: neighbours within this radius fit each point's tangent plane
  int minNeighbours = 5;  ///< fewer than this (isolated points): the point is dropped
};

/// Each normal is flipped so that it faces the viewpoints (the sum of its cosines to them is positive).
/// Errors: no finite point, no viewpoint, a non-finite viewpoint, radius <= 0.
Expected<Cloud> estimateNormals(const Cloud& cloud, std::span<const Eigen::Vector3d> viewpoints,
                                const NormalParams& params = {});

struct OutlierParams {
  int neighbours = 20;   ///< k of the mean distance to the k nearest neighbours
  double stddevs = 2.0;  ///< points whose mean distance exceeds the global mean by this many deviations go
};

/// Errors: no finite point, k < 1, stddevs <= 0.
Expected<Cloud> removeOutliers(const Cloud& cloud, const OutlierParams& params = {});

/// One point per occupied voxel of edge `leaf` (m): the mean position, the mean normal (renormalised) and
/// the mean colour. Errors: no finite point, leaf <= 0 or so small that the grid would overflow.
Expected<Cloud> voxelDownsample(const Cloud& cloud, double leaf = 0.002);

/// Each sample moved onto the least-squares plane of the `support` points within `radius` of it, along
/// that plane's normal, which becomes its normal (turned to the side of the sample's own normal). A voxel
/// grid's centroids of a noisy surface are biased where the surface crosses a voxel boundary (the noise is
/// cut in two); the plane through every point around removes that and averages the noise over all views.
/// Samples with fewer than 6 support points around keep their position. Errors: no finite sample or
/// support point, radius <= 0.
Expected<Cloud> projectToLocalPlanes(const Cloud& samples, const Cloud& support, double radius = 0.002);

}  // namespace skinlaser
