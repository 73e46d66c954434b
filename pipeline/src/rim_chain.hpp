#pragma once
// Shots along a region's rim: on skin bounded by eyes, brows and lips, a lattice meets the outline at
// whatever phase it happens to have, and a band about a spot wide along the edge stays mostly unshot
// (a disk fits there only where the lattice's last row leaves room for a whole one). A chain of disks that
// each touch the edge and their neighbour covers that band as densely as a row can.
//  - The cells where a disk fits (every disk inside the region, clear of shots already placed) form the
//    admissible set; its outline (each closed contour of the raster mask) is where a disk touches the edge.
//  - Walking each contour (longest first), a site is put where its 3D distance from the previous one is
//    exactly one step (interpolated between contour cells), and kept when its disk fits and it keeps a step
//    from every site kept so far. The walk starts at several points of the contour; the start that keeps
//    most sites wins.
#include <cstdint>
#include <functional>
#include <vector>

#include "region_raster.hpp"
#include "surface_lattice.hpp"

namespace skinlaser::detail {

struct RimChainParams {
  double step = 0.004;  ///< m, least 3D distance between two sites
  int starts = 16;      ///< walk starts tried per contour, evenly along it
};

/// `fits`: per raster cell, a disk centred on the surface over it would be accepted. `accept`: the full
/// test for a site between cells (its disk on the region, clear of shots already placed). Returns the
/// chains, one per contour in order along it.
std::vector<std::vector<LatticeSite>> rimChain(const RegionFrame& frame, const RegionRaster& raster,
                                               const std::vector<std::uint8_t>& fits,
                                               const std::function<bool(const LatticeSite&)>& accept,
                                               const RimChainParams& params);

}  // namespace skinlaser::detail
