#pragma once
// The lattice at the orientation and phase that hold the most shots (shot_layout.hpp): the region
// rasterised in its frame, the phases ranked on one lattice shifted across the raster, and the best few
// grown exactly.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "pipeline/shot_layout.hpp"
#include "region_raster.hpp"
#include "shot_disk.hpp"
#include "surface_lattice.hpp"

namespace skinlaser::detail {

/// The region rasterised in its frame, with the cells where a shot would be accepted.
struct PreparedRegion {
  RegionFrame frame;
  std::unique_ptr<RegionRaster> raster;
  std::vector<std::uint8_t> fits;
};

/// The region rasterised in its frame from its points (in the world) and those around it, with the
/// acceptance map.
PreparedRegion prepareRegion(const RegionFrame& frame, const std::vector<Eigen::Vector3d>& pos,
                             const std::vector<Eigen::Vector3d>& nrm, const RegionSurroundings& around,
                             double pointSpacing, double holeRadius, const DiskPattern& disk,
                             const ShotLayoutParams& params);

/// A lattice grown at one orientation and phase: the accepted sites per row, and how many it grew.
struct Candidate {
  std::vector<std::vector<LatticeSite>> rows;  ///< the accepted sites per lattice row
  std::size_t accepted = 0, sites = 0;
  double angle = 0, phaseS = 0, phaseT = 0;
};

/// The lattice at the orientation and phase that hold the most shots. Per orientation (rows turned by an
/// angle in the region's plane), phaseSteps^2 phases (row 0's position across, its first site's along) are
/// ranked, and finer ones around the best few; the best exactPhases of all orientations are grown.
Candidate searchLattice(const PreparedRegion& region, std::span<const double> angles,
                        const std::function<bool(const LatticeSite&)>& accepted, const ShotLayoutParams& params,
                        int exactPhases);

}  // namespace skinlaser::detail
