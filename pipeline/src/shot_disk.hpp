#pragma once
// The tests of a shot's disk on a region's raster: whether it may be shot there (on the region, clear of
// the points that bound it), the cells where it may, and the normal of the skin it covers.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <span>
#include <vector>

#include "pipeline/point_index.hpp"
#include "pipeline/shot_layout.hpp"
#include "region_raster.hpp"
#include "surface_lattice.hpp"

namespace skinlaser::detail {

/// Unit directions of the samples the disk test checks: rimSamples on the rim, half as many (turned by half
/// a sample) at 0.6 of the radius.
struct DiskPattern {
  explicit DiskPattern(int rimSamples) {
    for (int ring = 0; ring < 2; ++ring) {
      const int samples = ring == 0 ? rimSamples : std::max(4, rimSamples / 2);
      for (int k = 0; k < samples; ++k) {
        const double phi = 2 * std::numbers::pi * (k + 0.5 * ring) / samples;
        (ring == 0 ? rim : inner).emplace_back(std::cos(phi), std::sin(phi));
      }
    }
  }
  std::vector<Eigen::Vector2d> rim, inner;
};

/// The disk of radius r at x (tangent plane of normal m) may be shot: its centre on the region, no bounding
/// point on it, the pattern's points of its rim and at 0.6 r on the region or a shared neighbour.
bool diskOnRegion(const RegionFrame& frame, const RegionRaster& raster, const Eigen::Vector3d& x,
                  const Eigen::Vector3d& m, double r, const DiskPattern& disk);

/// A site's disk may be shot: it lies on the region (with disksInside off: its centre does).
bool diskAccepted(const RegionFrame& frame, const RegionRaster& raster, const LatticeSite& site, double r,
                  const DiskPattern& disk, bool disksInside);

/// Per raster cell: a shot at the surface point over the cell's centre would be accepted (its disk lies on
/// the region, or with disksInside off its centre does, and it keeps one step from every placed shot).
std::vector<std::uint8_t> acceptanceMap(const RegionFrame& frame, const RegionRaster& raster,
                                        std::span<const LayoutShot> placed, double step, double r,
                                        const DiskPattern& disk, bool disksInside);

/// The unit normal of the skin a disk at x covers: the mean of the normals of the region points within
/// `radius` (the averaging kernel k_avg as wide as the spot), widened to the six nearest points where the
/// sampling is too sparse to put six under the spot (a 2 mm scan voxel leaves about three under a 4 mm
/// spot). None when even the sixth nearest lies farther than `reach` (no sampled skin under the site: the
/// raster bridged a gap), when their normals disagree so much that their mean is shorter than half a unit
/// (a crease or flipped normals), or when it faces away from the region's side (the surface folds under
/// itself there).
std::optional<Eigen::Vector3d> shotNormal(const PointIndex& index, const std::vector<Eigen::Vector3d>& nrm,
                                          const Eigen::Vector3d& x, double radius, double reach,
                                          const Eigen::Vector3d& side);

}  // namespace skinlaser::detail
