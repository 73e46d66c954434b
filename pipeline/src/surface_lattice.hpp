#pragma once
// A lattice of sites on a rasterised surface (region_raster.hpp), grown row by row with exact 3D distances:
//  - row 0 runs through (phaseS, phaseT) along s (or turned by `angle`), its sites one step apart (chord)
//    both ways;
//  - each next row (both ways from row 0) puts a site at distance `step` from two neighbours of the row
//    before: the apex of their equilateral triangle (hexagonal lattice), or one step straight across and
//    sqrt(2) steps from the next neighbour (square lattice);
//  - a site that comes out nearer than `step` to its predecessor in the row (rows converge on a curved
//    surface) slides along the row until it is exactly one step from it, still one step from its parent.
// On a plane this is the exact hexagonal / square lattice; on a curved surface neighbours stay at least one
// step apart wherever the construction succeeds. The rows cover the whole grid; callers keep the sites
// whose disks lie on the region.
#include <Eigen/Core>
#include <vector>

#include "region_raster.hpp"

namespace skinlaser::detail {

struct LatticeSite {
  double s = 0, t = 0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< on the surface, in the frame's parent (world)
};

struct LatticeParams {
  double step = 0.004;  ///< m, distance between neighbouring sites
  bool hexagonal = true;
  double phaseS = 0;  ///< m, s of row 0's first site
  double phaseT = 0;  ///< m, t of row 0
  double angle = 0;   ///< rad, direction of row 0 in the (s, t) plane (0: along s)
};

/// Rows in order across (increasing t when angle = 0), each row's sites in order along it.
std::vector<std::vector<LatticeSite>> growLattice(const RegionFrame& frame, const RegionRaster& raster,
                                                  const LatticeParams& params);

/// The surface's unit normal at (s, t), from the raster's height slopes (in world coordinates).
Eigen::Vector3d surfaceNormal(const RegionFrame& frame, const RegionRaster& raster, double s, double t);

}  // namespace skinlaser::detail
