#pragma once
// A lattice of sites on a rasterised surface (region_raster.hpp), with exact 3D distances between
// neighbours.
//  - Square lattice, grown row by row: row 0 runs through (phaseS, phaseT) along s (or turned by `angle`),
//    its sites one step apart (chord) both ways; each next row (both ways from row 0) puts a site one step
//    straight across from each site of the row before and sqrt(2) steps from the next one. A site that
//    comes out nearer than `step` to its predecessor in the row (rows converge on a curved surface) slides
//    along the row until it is exactly one step from it, still one step from its parent.
//  - Hexagonal lattice, grown as a front (growFront) from row 0's first two sites: every site one step
//    from two sites placed before it, the candidate nearest the seed first. Where the surface curves, the
//    front takes up the mismatch where it arises, site by site, and the lattice stays close-packed (rows
//    grown one from the other carry it on to their ends: of the Lee Perry-Smith forehead's shots, 176 of
//    403 had six neighbours within 1.2 spots that way, 252 of 410 grown as a front).
// On a plane these are the exact square / hexagonal lattices; on a curved surface neighbours stay at least
// one step apart wherever the construction succeeds. The lattices cover the whole grid; callers keep the
// sites whose disks lie on the region.
#include <Eigen/Core>
#include <functional>
#include <span>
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

/// Sites grown as a front from `seeds`: each new site lies one step from two sites placed before it, at
/// least a step from every other, in the grid, and passes `accept`; of the candidates, the one with the
/// least `key` is placed first. Returns the new sites (not the seeds) in rows across `angle`, each in order
/// along it.
std::vector<std::vector<LatticeSite>> growFront(const RegionFrame& frame, const RegionRaster& raster,
                                                std::span<const LatticeSite> seeds, double step, double angle,
                                                const std::function<bool(const LatticeSite&)>& accept,
                                                const std::function<double(const LatticeSite&)>& key);

/// Puts the sites in order along `along` (a unit direction in the (s, t) plane); sites level along it keep
/// their order.
void sortAlong(std::vector<LatticeSite>& row, const Eigen::Vector2d& along);

/// The surface's unit normal at (s, t), from the raster's height slopes (in world coordinates).
Eigen::Vector3d surfaceNormal(const RegionFrame& frame, const RegionRaster& raster, double s, double t);

}  // namespace skinlaser::detail
