#pragma once
// How well a set of laser shots covers a region of skin. Each shot is a disk of the spot diameter on the
// surface, centred at the shot position; a surface point is inside a shot when its distance to the centre
// along the surface (surface_distance.hpp) is at most the spot radius and it faces the same way as the
// shot (normals within 90 degrees; this keeps a disk on one side of a thin feature). Areas are surface
// areas: every region point carries the area it stands for (given, or estimated from its k nearest
// neighbours), so a sloped or curved region counts its true area, not its projection.
// The region's area is the sum of its points' areas. The covered (and the overlapped) area is measured on
// the disks: each is sampled evenly in its tangent plane, and a sample counts where it lies over the
// region's skin (nearer a region point than any other point around). Counting the region points inside
// the disks instead would measure the sampling as much as the disks: on a scan with some 15 points under a
// disk, a layout whose shots sit where the points are dense (the paper's kernel means) would be credited
// with more skin than its disks hold.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser {

struct ShotDisk {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, out of the skin
};

struct CoverageParams {
  double spotDiameter = 0.004;  ///< m
  /// k of the per-point area estimate pi rho_k^2 / k (rho_k: distance to the k-th neighbour). Unbiased for a
  /// random sampling; on a square grid k = 16 gives 0.98 of the cell area.
  int areaNeighbors = 16;
  /// Samples per disk for the covered and the overlapped area.
  int diskSamples = 256;
  /// A disk's sample lies over the region when a region point is within this many times its patch radius
  /// sqrt(area / pi) (at most three times the region's median): on a random sampling the nearest point is
  /// farther than 3 patch radii from 0.01 % of the surface; a regular grid's region ends 1.7 spacings past
  /// its outermost points.
  double regionReach = 3.0;
};

struct CoverageResult {
  double area = 0;             ///< m^2, surface area of the region
  double coveredFraction = 0;  ///< Phi: area inside at least one shot / area
  double overlapFraction = 0;  ///< area inside two or more shots / area
  /// m: the farthest any region point is from the nearest shot disk (0 when every point is covered;
  /// +infinity without shots).
  double largestGap = 0;
  std::size_t points = 0;
  std::size_t shots = 0;
};

/// `pointAreas` (m^2 per point) may be empty: then they are estimated. `others`: points of the skin around
/// the region that are not its own (other regions, untreated skin), where known: a disk's sample nearer to
/// one of them than to every region point lies over that skin, not the region's (without them, everything
/// within the reach of a region point counts). Fails on an empty region, a non-finite point or normal,
/// non-finite shots, a spot diameter that is not positive, fewer than 16 samples per disk or a reach that
/// is not positive.
Expected<CoverageResult> evaluateCoverage(std::span<const SurfacePoint> region, std::span<const ShotDisk> shots,
                                          const CoverageParams& params, std::span<const double> pointAreas = {},
                                          std::span<const SurfacePoint> others = {});

/// Per-point areas from the k nearest neighbours (k = params.areaNeighbors), m^2.
Expected<std::vector<double>> estimatePointAreas(std::span<const SurfacePoint> region, int neighbors);

}  // namespace skinlaser
