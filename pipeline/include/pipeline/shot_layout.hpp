#pragma once
// Laser shots over one region of skin, as rows visited in S order (boustrophedon). The rows run along the
// region's longer extent (the in-plane direction across which the region is narrowest is the one the rows
// are stacked along: horizontal rows on the forehead, vertical ones on the nose).
//  - SPath: the paper's layout, rows one spot apart, shots one spot apart along each row (square lattice,
//    pi/4 = 78.5 % on an infinite plane);
//  - Hex: rows spot * sqrt(3) / 2 apart, every other row shifted by half a spot (hexagonal lattice,
//    pi / (2 sqrt 3) = 90.7 % on an infinite plane).
// The region is rasterised as a height field over its own plane; the lattice is grown on that surface
// (surface_lattice.hpp) with exact 3D distances between neighbours (so spacing holds along the surface, as the paper's
// strip width d_s = spot / cos(o_x) does for one strip), and its phase (where row 0 and its first shot
// lie) is searched for the most shots in the region. Partial rows at the edges are kept, every row is
// visited. A lattice meets the outline at whatever phase it has, so the hexagonal layout is also tried with
// a chain of disks along the rim (each touching the edge and its neighbour, rim_chain.hpp), filled inwards
// by disks that each touch two before them; the one holding more shots is kept. With disksInside (the default) a shot
// is kept only if its whole disk lies on the region: no point that bounds the region lies within the spot's radius of
// it, and rim and inner points of the disk, on the tangent plane, fall on region cells (where a Gaussian vote of the
// labelled points gives the cell to the region: a smooth outline through the sampling that follows concave outlines and
// holes, see region_raster.hpp). Each shot's normal is the normalised mean normal of the region points within the
// averaging kernel (the paper's k_avg, widened to the six nearest points on a sampling too sparse to put six under it);
// its position is on the surface fitted to them. No two shots of the layout are closer than one spot along the surface
// (a final check drops any that are).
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
  /// m, radius of the averaging kernel k_avg whose points' mean normal is a shot's normal (0: the spot's)
  double normalRadius = 0;
  /// m, least radius of the sampling holes closed in the region's raster; raised to what the sampling
  /// needs (the 99.5th percentile of the distance from a random spot of the surface to its nearest sample)
  double supportTolerance = 0.0005;
  int rimSamples = 24;  ///< points checked on each disk's rim (and half as many at 0.6 of the radius)
  /// Relative margin added to the distance between neighbouring shots (for the surface's sampling error).
  double spacingMargin = 0.002;
  int phaseSteps = 12;    ///< lattice phases ranked along and across the rows (phaseSteps^2, then finer)
  int refinedPhases = 8;  ///< the best coarse phases searched finer around (at a quarter of the step)
  /// Of all those, at every orientation tried, the best ranked grown exactly; the one holding most shots
  /// wins. Square lattice (the paper's layout, one orientation):
  int exactPhases = 32;
  /// The same for the hexagonal lattice (four orientations, each grown as a front, which costs more per
  /// lattice; 12 held as many shots as 32 on both test heads).
  int hexExactPhases = 12;
  /// Then add a disk wherever one still fits (along ragged edges, at the lattice's defects on curved skin),
  /// nearest the region's edge first; it joins the nearest row.
  bool fillGaps = true;
  /// Hexagonal layout: also try a chain of disks that each touch the region's edge and their neighbour,
  /// filled from there inwards by disks that each touch two placed before them, and keep it where it holds
  /// more shots (narrow or ragged regions: the upper lip, the nose).
  bool rimChain = true;
  /// Hexagonal layout: then add a disk where a hole is nearly a spot wide, the shots around it giving way
  /// (each moves by at most a fraction of a spot; shot_relaxation.hpp).
  bool relax = true;
};

struct LayoutShot {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, on the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, out of the skin
  int row = 0;
};

struct RegionShotLayout {
  std::vector<LayoutShot> shots;                              ///< in visiting (S) order
  int rows = 0;                                               ///< rows holding at least one shot
  Eigen::Vector3d rowDirection = Eigen::Vector3d::UnitX();    ///< along the rows
  Eigen::Vector3d stackDirection = Eigen::Vector3d::UnitY();  ///< across the rows
  std::size_t candidates = 0;       ///< lattice sites of the chosen phase over the region's grid
  std::size_t rejectedOutside = 0;  ///< of those, sites whose disk would leave the region
  std::size_t rejectedSpacing = 0;  ///< sites dropped because another shot was nearer than a spot
  std::size_t rejectedOffSkin = 0;  ///< sites with no sampled skin under them, or skin facing away
  std::size_t gapShots = 0;         ///< shots added off the lattice where a disk still fitted
  std::size_t rimShots = 0;         ///< shots of the chain along the region's rim
  std::size_t relaxedShots = 0;     ///< shots added where the shots around a hole gave way
  double pointSpacing = 0;          ///< m, median nearest-neighbour distance of the region's points
  double holeRadius = 0;            ///< m, sampling holes closed in the region's raster
  double area = 0;                  ///< m^2, the region's raster area projected on its plane
};

/// What lies around a region when several are planned together.
struct RegionSurroundings {
  std::span<const SurfacePoint> bounding;  ///< points no disk may cover (unselected regions, unlabelled skin)
  /// Points of neighbouring selected regions that a disk may cover across the seam (no shot centre on them).
  std::span<const SurfacePoint> shared;
  std::span<const LayoutShot> placed;  ///< shots planned already: every new shot keeps one spot clear of them
};

/// `region`: the region's points (with normals); `others`: points of the cloud outside the region (other
/// regions and unlabelled skin) that bound it. Fails (for this region) when it has too few points, points
/// without a valid normal, or is smaller than one spot.
Expected<RegionShotLayout> layoutShots(std::span<const SurfacePoint> region, std::span<const SurfacePoint> others,
                                       const ShotLayoutParams& params);
/// The same within surroundings: bounded by `bounding`, disks may reach over `shared`, clear of `placed`.
Expected<RegionShotLayout> layoutShotsWithin(std::span<const SurfacePoint> region, const RegionSurroundings& around,
                                             const ShotLayoutParams& params);

}  // namespace skinlaser
