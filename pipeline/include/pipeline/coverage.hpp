#pragma once
// How well a set of laser shots covers a region of skin. Each shot is a disk of the spot diameter on the
// surface, centred at the shot position; a surface point is inside a shot when its distance to the centre
// along the surface (surface_distance.hpp) is at most the spot radius and it faces the same way as the
// shot (normals within 90 degrees; this keeps a disk on one side of a thin feature). Areas are surface areas: every
// region point carries the area it stands for (given, or estimated from its k nearest neighbours), so a
// sloped or curved region counts its true area, not its projection.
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

/// `pointAreas` (m^2 per point) may be empty: then they are estimated. Fails on an empty region, a
/// non-finite point or normal, non-finite shots, or a spot diameter that is not positive.
Expected<CoverageResult> evaluateCoverage(std::span<const SurfacePoint> region, std::span<const ShotDisk> shots,
                                          const CoverageParams& params, std::span<const double> pointAreas = {});

/// Per-point areas from the k nearest neighbours (k = params.areaNeighbors), m^2.
Expected<std::vector<double>> estimatePointAreas(std::span<const SurfacePoint> region, int neighbors);

}  // namespace skinlaser
