#pragma once
// Laser shots over one region of skin, as rows visited in S order (boustrophedon). The rows run along the
// region's longer extent (the in-plane direction across which the region is narrowest is the one the rows
// are stacked along: horizontal rows on the forehead, vertical ones on the nose). Distances are measured
// along the surface: row positions and shot steps follow the region's height profile, as the paper's
// strip width d_s = spot / cos(o_x) does for one strip.
//  - SPath: the paper's layout, rows one spot apart, shots one spot apart along each row (square lattice,
//    pi/4 = 78.5 % on an infinite plane);
//  - Hex: rows spot * sqrt(3) / 2 apart, every other row shifted by half a spot (hexagonal lattice,
//    pi / (2 sqrt 3) = 90.7 % on an infinite plane).
// The first row lies half a spot inside the region, the last partial row is kept, every row is visited.
// With disksInside (the default) a shot is kept only if its whole disk lies on the region: points on the
// disk's rim must have a region point nearer than any point of another region, within the sampling
// tolerance (this follows concave outlines and holes). Shot position and normal are the mean over the
// region points within the averaging kernel (the paper's k_avg). No two shots of the layout are closer than
// one spot (disks never overlap).
#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser {

enum class ShotPattern { SPath, Hex };
const char* toString(ShotPattern pattern);  ///< "s-path", "hex"

struct ShotLayoutParams {
  ShotPattern pattern = ShotPattern::Hex;
  double spotDiameter = 0.004;  ///< m
  bool disksInside = true;
  double kernelRadius = 0.0015;      ///< m, k_avg: region points averaged into a shot's position and normal
  double supportTolerance = 0.0005;  ///< m, least rim tolerance; raised to 0.75 x the region's point spacing
  int rimSamples = 16;               ///< points checked on each disk's rim
  double profileBin = 0.0005;        ///< m, bin width of the height profiles that give surface distances
  /// Relative margin added to the row pitch and the shot step, for the error of the profiles' surface
  /// distances (so that neighbours never come out closer than one spot).
  double spacingMargin = 0.002;
};

struct LayoutShot {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, out of the skin
  int row = 0;
};

struct RegionShotLayout {
  std::vector<LayoutShot> shots;  ///< in visiting (S) order
  int rows = 0;                   ///< rows the region spans (including rows where no disk fits)
  Eigen::Vector3d rowDirection = Eigen::Vector3d::UnitX();    ///< along the rows
  Eigen::Vector3d stackDirection = Eigen::Vector3d::UnitY();  ///< across the rows
  std::size_t candidates = 0;                                 ///< lattice sites looked at
  std::size_t rejectedOutside = 0;                            ///< sites whose disk would leave the region
  std::size_t rejectedSpacing = 0;  ///< sites dropped because another shot was nearer than a spot
  double pointSpacing = 0;          ///< m, median nearest-neighbour distance of the region's points
};

/// `region`: the region's points (with normals); `others`: points of the cloud outside the region (other
/// regions and unlabelled skin) that bound it. Fails (for this region) when it has too few points, points
/// without a valid normal, or is smaller than one spot.
Expected<RegionShotLayout> layoutShots(std::span<const SurfacePoint> region, std::span<const SurfacePoint> others,
                                       const ShotLayoutParams& params);

}  // namespace skinlaser
