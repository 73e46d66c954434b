#include "shot_disk.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace skinlaser::detail {

namespace {

/// A point that bounds the region (one of the raster's others) lies on the disk of radius r at x, over
/// (s, t): nearer than r in 3D. The raster's outline is a vote, which a stray point of other skin (such as an
/// eyelid's) does not carve out of the region; a disk must still not cover it.
bool coversBoundingPoint(const RegionFrame& frame, const RegionRaster& raster, double s, double t,
                         const Eigen::Vector3d& x, double r) {
  return raster.otherWithin(s, t, frame.toLocal(x), r * (1 - 1e-9));
}

/// Clears the cells of `fits` whose surface point lies within `step` (3D) of x.
void clearAround(const RegionFrame& frame, const RegionRaster& raster, std::vector<std::uint8_t>& fits,
                 const Eigen::Vector3d& x, double step) {
  const Eigen::Vector3d l = frame.toLocal(x);
  if (l.x() < raster.sBegin() - step || l.x() > raster.sEnd() + step || l.y() < raster.tBegin() - step ||
      l.y() > raster.tEnd() + step) {
    return;
  }
  const int reach = static_cast<int>(std::ceil(step / raster.cell())) + 1;
  const int c0 = static_cast<int>(std::floor((l.x() - raster.sBegin()) / raster.cell()));
  const int r0 = static_cast<int>(std::floor((l.y() - raster.tBegin()) / raster.cell()));
  for (int rr = std::max(0, r0 - reach); rr <= std::min(raster.rows() - 1, r0 + reach); ++rr) {
    for (int cc = std::max(0, c0 - reach); cc <= std::min(raster.cols() - 1, c0 + reach); ++cc) {
      const std::size_t k =
          static_cast<std::size_t>(rr) * static_cast<std::size_t>(raster.cols()) + static_cast<std::size_t>(cc);
      if (!fits[k]) continue;
      const double s = raster.cellS(k), t = raster.cellT(k);
      if ((frame.toWorld(s, t, raster.height(s, t)) - x).squaredNorm() < step * step) fits[k] = 0;
    }
  }
}

}  // namespace

/// The disk of radius r at x (tangent plane of normal m) may be shot: its centre on the region, no bounding
/// point on it, the pattern's points of its rim and at 0.6 r on the region or a shared neighbour.
bool diskOnRegion(const RegionFrame& frame, const RegionRaster& raster, const Eigen::Vector3d& x,
                  const Eigen::Vector3d& m, double r, const DiskPattern& disk) {
  Eigen::Vector3d u = frame.a - frame.a.dot(m) * m;
  if (u.norm() < 1e-6) u = m.unitOrthogonal();
  u.normalize();
  const Eigen::Vector3d v = m.cross(u);
  const Eigen::Vector3d centre = frame.toLocal(x);
  if (!raster.onRegion(centre.x(), centre.y()) || coversBoundingPoint(frame, raster, centre.x(), centre.y(), x, r)) {
    return false;
  }
  // Nothing off the selection within the projected disk's minor semi-axis (small islands of excluded skin
  // that the rim samples could miss), less a cell for the raster's quantisation.
  const double selectionEdge = raster.selectionEdgeDistance(centre.x(), centre.y());
  if (selectionEdge < r * std::abs(m.dot(frame.n)) - raster.cell()) return false;
  // The projected disk lies within r of its centre: nothing to sample when the selection reaches farther.
  if (selectionEdge >= r + raster.cell()) return true;
  // The samples in the frame: centre + radius (cos u + sin v), projected.
  const Eigen::Vector2d cu(u.dot(frame.a), u.dot(frame.b)), cv(v.dot(frame.a), v.dot(frame.b));
  const Eigen::Vector2d c(centre.x(), centre.y());
  for (const auto& [dirs, radius] : {std::pair{&disk.rim, r}, std::pair{&disk.inner, 0.6 * r}}) {
    for (const Eigen::Vector2d& d : *dirs) {
      const Eigen::Vector2d q = c + radius * (d.x() * cu + d.y() * cv);
      if (!raster.onSelection(q.x(), q.y())) return false;
    }
  }
  return true;
}

/// The unit normal of the skin a disk at x covers: the mean of the normals of the region points within
/// `radius` (the averaging kernel k_avg as wide as the spot), widened to the six nearest points where the
/// sampling is too sparse to put six under the spot (a 2 mm scan voxel leaves about three under a 4 mm
/// spot). None when even the sixth nearest lies farther than `reach` (no sampled skin under the site: the
/// raster bridged a gap), when their normals disagree so much that their mean is shorter than half a unit
/// (a crease or flipped normals), or when it faces away from the region's side (the surface folds under
/// itself there).
std::optional<Eigen::Vector3d> shotNormal(const PointIndex& index, const std::vector<Eigen::Vector3d>& nrm,
                                          const Eigen::Vector3d& x, double radius, double reach,
                                          const Eigen::Vector3d& side) {
  constexpr std::size_t kMinPoints = 6;
  auto near = index.withinRadius(x, radius);
  if (near.size() < kMinPoints) {
    near = index.nearest(x, kMinPoints);
    if (near.size() < kMinPoints || near.back().distance2 > reach * reach) return std::nullopt;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Neighbor& nb : near) mean += nrm[nb.index];
  mean /= static_cast<double>(near.size());
  if (mean.norm() < 0.5 || mean.dot(side) <= 0) return std::nullopt;
  return mean.normalized();
}

/// A site's disk may be shot: it lies on the region (with disksInside off: its centre does).
bool diskAccepted(const RegionFrame& frame, const RegionRaster& raster, const LatticeSite& site, double r,
                  const DiskPattern& disk, bool disksInside) {
  if (!disksInside) return raster.onRegion(site.s, site.t);
  // Nothing off the selection within the radius (and a cell): the disk fits, whatever its normal.
  if (raster.onRegion(site.s, site.t) && raster.selectionEdgeDistance(site.s, site.t) >= r + raster.cell()) {
    return !coversBoundingPoint(frame, raster, site.s, site.t, site.x, r);
  }
  return diskOnRegion(frame, raster, site.x, surfaceNormal(frame, raster, site.s, site.t), r, disk);
}

/// Per raster cell: a shot at the surface point over the cell's centre would be accepted (its disk lies on
/// the region, or with disksInside off its centre does, and it keeps one step from every placed shot).
std::vector<std::uint8_t> acceptanceMap(const RegionFrame& frame, const RegionRaster& raster,
                                        std::span<const LayoutShot> placed, double step, double r,
                                        const DiskPattern& disk, bool disksInside) {
  std::vector<std::uint8_t> ok(raster.cellCount(), 0);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(ok.size()); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!raster.cellOnRegion(k)) continue;
    const double s = raster.cellS(k), t = raster.cellT(k);
    ok[k] = diskAccepted(frame, raster, {s, t, frame.toWorld(s, t, raster.height(s, t))}, r, disk, disksInside);
  }
  for (const LayoutShot& p : placed) clearAround(frame, raster, ok, p.position, step);
  return ok;
}

}  // namespace skinlaser::detail
