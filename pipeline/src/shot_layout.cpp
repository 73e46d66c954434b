#include "pipeline/shot_layout.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>

#include "pipeline/point_index.hpp"
#include "pipeline/surface_distance.hpp"
#include "region_raster.hpp"
#include "rim_chain.hpp"
#include "shot_relaxation.hpp"
#include "site_bins.hpp"
#include "spacing_grid.hpp"
#include "surface_lattice.hpp"

namespace skinlaser {

namespace {

using detail::LatticeSite;
using detail::RegionFrame;
using detail::RegionRaster;
using detail::SpacingGrid;

/// The region's plane: through its centroid, normal to its mean normal (the view along which the region is
/// most nearly a height field; a least-squares plane tilts away from it on regions that wrap around the
/// head, such as the forehead). The rows run along the in-plane direction across which the region is
/// narrowest.
RegionFrame chooseFrame(const std::vector<Eigen::Vector3d>& pos, const Eigen::Vector3d& meanNormal) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pos) centroid += p;
  centroid /= static_cast<double>(pos.size());
  const Eigen::Vector3d n = meanNormal.normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  RegionFrame frame;
  frame.origin = centroid;
  frame.n = n;
  double bestWidth = std::numeric_limits<double>::infinity();
  for (int deg = 0; deg < 180; deg += 3) {
    const double th = deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d a = std::cos(th) * e1 + std::sin(th) * e2;
    const Eigen::Vector3d b = n.cross(a);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& p : pos) {
      const double t = (p - centroid).dot(b);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (hi - lo < bestWidth - 1e-9) {
      bestWidth = hi - lo;
      frame.a = a;
      frame.b = b;
    }
  }
  return frame;
}

double medianSpacing(const PointIndex& index, const std::vector<Eigen::Vector3d>& pos) {
  std::vector<double> nn;
  const std::size_t step = std::max<std::size_t>(1, pos.size() / 2000);
  for (std::size_t i = 0; i < pos.size(); i += step) {
    const auto k = index.nearest(pos[i], 2);
    if (k.size() == 2) nn.push_back(std::sqrt(k[1].distance2));
  }
  if (nn.empty()) return 0.0;
  std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
  return nn[nn.size() / 2];
}

/// How far a spot of this surface can be from its nearest sample: probes scattered around the points
/// (within two spacings, in their tangent planes); the 99.5th percentile. Random samplings give about
/// three spacings, regular grids 0.7.
double samplingHoleRadius(const PointIndex& index, const std::vector<Eigen::Vector3d>& pos,
                          const std::vector<Eigen::Vector3d>& nrm, double spacing) {
  std::uint64_t state = 0x9e3779b97f4a7c15ull;
  auto uniform = [&state] {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  std::vector<double> probe;
  const std::size_t count = std::min<std::size_t>(2000, pos.size());
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = static_cast<std::size_t>(uniform() * static_cast<double>(pos.size())) % pos.size();
    const Eigen::Vector3d m = nrm[i].normalized();
    const Eigen::Vector3d u = m.unitOrthogonal(), v = m.cross(u);
    const double rho = 2.0 * spacing * std::sqrt(uniform()), phi = 2 * std::numbers::pi * uniform();
    const auto nn = index.nearest(pos[i] + rho * (std::cos(phi) * u + std::sin(phi) * v), 1);
    if (!nn.empty()) probe.push_back(std::sqrt(nn[0].distance2));
  }
  if (probe.empty()) return 0.0;
  const auto at = static_cast<std::ptrdiff_t>(0.995 * static_cast<double>(probe.size() - 1));
  std::nth_element(probe.begin(), probe.begin() + at, probe.end());
  return probe[static_cast<std::size_t>(at)];
}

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

/// A point that bounds the region (one of the raster's others) lies on the disk of radius r at x, over
/// (s, t): nearer than r in 3D. The raster's outline is a vote, which a stray point of other skin (such as an
/// eyelid's) does not carve out of the region; a disk must still not cover it.
bool coversBoundingPoint(const RegionFrame& frame, const RegionRaster& raster, double s, double t,
                         const Eigen::Vector3d& x, double r) {
  return raster.otherWithin(s, t, frame.toLocal(x), r * (1 - 1e-9));
}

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

/// A site may be shot: a step clear of the shots placed before, and its disk on the region (with
/// disksInside off: its centre).
bool diskAccepted(const RegionFrame& frame, const RegionRaster& raster, const LatticeSite& site, double r,
                  const DiskPattern& disk, bool disksInside) {
  if (!disksInside) return raster.onRegion(site.s, site.t);
  // Nothing off the selection within the radius (and a cell): the disk fits, whatever its normal.
  if (raster.onRegion(site.s, site.t) && raster.selectionEdgeDistance(site.s, site.t) >= r + raster.cell()) {
    return !coversBoundingPoint(frame, raster, site.s, site.t, site.x, r);
  }
  return diskOnRegion(frame, raster, site.x, detail::surfaceNormal(frame, raster, site.s, site.t), r, disk);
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

/// The shots placed before that lie near the region, binned on its plane: the spacing test of the
/// relaxation's many tries (a cheaper lookup than the 3D hash's).
class PlacedNearby {
 public:
  PlacedNearby(const RegionFrame& frame, const RegionRaster& raster, std::span<const LayoutShot> placed, double step)
      : m_bins(raster, step) {
    for (const LayoutShot& p : placed) {
      const Eigen::Vector3d l = frame.toLocal(p.position);
      if (l.x() < raster.sBegin() - step || l.x() > raster.sEnd() + step || l.y() < raster.tBegin() - step ||
          l.y() > raster.tEnd() + step) {
        continue;  // farther than a step from every site on the raster
      }
      m_bins.insert(static_cast<int>(m_x.size()), l.x(), l.y());
      m_x.push_back(p.position);
    }
  }
  bool anyWithin(const LatticeSite& q, double d) const {
    return m_bins.anyNear(q.s, q.t, d, [&](int k) { return (m_x[k] - q.x).squaredNorm() < d * d; });
  }

 private:
  detail::SiteBins m_bins;
  std::vector<Eigen::Vector3d> m_x;
};

struct Candidate {
  std::vector<std::vector<LatticeSite>> rows;  ///< the accepted sites per lattice row
  std::size_t accepted = 0, sites = 0;
  double angle = 0, phaseS = 0, phaseT = 0;
};

/// Sites added off the lattice join the row of the site nearest to them (within twelve steps; the first
/// row otherwise), then every row is put back in order along it.
class RowJoiner {
 public:
  RowJoiner(const RegionRaster& raster, std::vector<std::vector<LatticeSite>>& rows, double step)
      : m_rows(rows), m_step(step), m_bins(raster, step) {
    for (std::size_t k = 0; k < rows.size(); ++k) {
      for (const LatticeSite& site : rows[k]) add(site, k);
    }
  }
  /// Some site of the rows lies nearer than `within`.
  bool anyWithin(const LatticeSite& q, double within) const { return nearest(q, within) != nullptr; }
  void join(const LatticeSite& q) {
    const Placed* neighbour = nearest(q, 3 * m_step);
    if (!neighbour) neighbour = nearest(q, 12 * m_step);
    const std::size_t row = neighbour ? neighbour->row : 0;
    if (m_rows.empty()) m_rows.emplace_back();
    m_rows[row].push_back(q);
    add(q, row);
  }
  /// Joins a site to the row of a site within three steps; false (nothing done) when there is none.
  bool joinNear(const LatticeSite& q) {
    if (!nearest(q, 3 * m_step)) return false;
    join(q);
    return true;
  }
  /// A row of its own, visited in the order given (a piece of the rim's chain away from the lattice).
  void appendRow(std::vector<LatticeSite> row) {
    for (const LatticeSite& q : row) add(q, m_rows.size());
    m_rows.push_back(std::move(row));
    m_ordered.push_back(m_rows.size() - 1);
  }
  /// Puts every row but those appended in order along the rows.
  void sortRows(const Eigen::Vector2d& along) {
    for (std::size_t k = 0; k < m_rows.size(); ++k) {
      if (std::find(m_ordered.begin(), m_ordered.end(), k) == m_ordered.end()) detail::sortAlong(m_rows[k], along);
    }
  }

 private:
  struct Placed {
    Eigen::Vector3d x;
    std::size_t row;
  };
  void add(const LatticeSite& q, std::size_t row) {
    m_bins.insert(static_cast<int>(m_placed.size()), q.s, q.t);
    m_placed.push_back({q.x, row});
  }
  /// The nearest site within `within`.
  const Placed* nearest(const LatticeSite& q, double within) const {
    const Placed* best = nullptr;
    double bestD = within;
    m_bins.forEachNear(q.s, q.t, within, [&](int k) {
      const Placed& p = m_placed[static_cast<std::size_t>(k)];
      const double d = (p.x - q.x).norm();
      if (d < bestD) {
        bestD = d;
        best = &p;
      }
    });
    return best;
  }
  std::vector<std::vector<LatticeSite>>& m_rows;
  std::vector<std::size_t> m_ordered;
  double m_step;
  detail::SiteBins m_bins;       ///< indices into m_placed
  std::vector<Placed> m_placed;  ///< every site of the rows, with its row
};

/// Puts a site into the row of the site nearest to it (the first row when there is none), next to that
/// site on the side that lengthens the row's path least.
void joinInPlace(std::vector<std::vector<LatticeSite>>& rows, const LatticeSite& q) {
  std::size_t bestRow = 0, bestAt = 0;
  double bestD = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t i = 0; i < rows[r].size(); ++i) {
      const double d = (rows[r][i].x - q.x).squaredNorm();
      if (d < bestD) {
        bestD = d;
        bestRow = r;
        bestAt = i;
      }
    }
  }
  if (rows.empty()) rows.emplace_back();
  std::vector<LatticeSite>& row = rows[bestRow];
  if (row.empty()) {
    row.push_back(q);
    return;
  }
  // Inserting between a and b lengthens the path by |a q| + |q b| - |a b| (an end: by |a q|).
  auto added = [&](std::size_t at) {  // q goes before row[at]
    const double before = at > 0 ? (row[at - 1].x - q.x).norm() : 0.0;
    const double after = at < row.size() ? (row[at].x - q.x).norm() : 0.0;
    const double joined = at > 0 && at < row.size() ? (row[at - 1].x - row[at].x).norm() : 0.0;
    return before + after - joined;
  };
  const std::size_t at = added(bestAt) <= added(bestAt + 1) ? bestAt : bestAt + 1;
  row.insert(row.begin() + static_cast<std::ptrdiff_t>(at), q);
}

/// Disks that fit where the lattice left room (along ragged edges, at the lattice's defects): candidates on
/// a sub-grid of the region (an eighth of a step), nearest the region's edge first, each taken if its disk
/// lies on the region and it is at least one step from every site. Returns how many were added.
std::size_t fillGaps(const RegionFrame& frame, const RegionRaster& raster, RowJoiner& rows, double step, double r,
                     const SpacingGrid& placed, const DiskPattern& disk, const ShotLayoutParams& params) {
  struct Spot {
    double edge, s, t;
  };
  std::vector<Spot> spots;
  const double grid = step / 8;
  for (double t = raster.tBegin() + 0.5 * grid; t < raster.tEnd(); t += grid) {
    for (double s = raster.sBegin() + 0.5 * grid; s < raster.sEnd(); s += grid) {
      const double e = raster.edgeDistance(s, t);
      if (e > 0) spots.push_back({e, s, t});
    }
  }
  std::stable_sort(spots.begin(), spots.end(), [](const Spot& a, const Spot& b) { return a.edge < b.edge; });
  std::size_t added = 0;
  for (const Spot& sp : spots) {
    const LatticeSite q{sp.s, sp.t, frame.toWorld(sp.s, sp.t, raster.height(sp.s, sp.t))};
    if (rows.anyWithin(q, step * (1 - 1e-9)) || placed.anyWithin(q.x, step)) continue;
    if (params.disksInside &&
        !diskOnRegion(frame, raster, q.x, detail::surfaceNormal(frame, raster, q.s, q.t), r, disk)) {
      continue;
    }
    rows.join(q);
    ++added;
  }
  return added;
}

/// The region rasterised in its frame, with the cells where a shot would be accepted.
struct PreparedRegion {
  RegionFrame frame;
  std::unique_ptr<RegionRaster> raster;
  std::vector<std::uint8_t> fits;
};

PreparedRegion prepareRegion(const RegionFrame& frame, const std::vector<Eigen::Vector3d>& pos,
                             const std::vector<Eigen::Vector3d>& nrm, const RegionSurroundings& around,
                             double pointSpacing, double holeRadius, const DiskPattern& disk,
                             const ShotLayoutParams& params) {
  const double spot = params.spotDiameter;
  std::vector<Eigen::Vector3d> local(pos.size()), localNormals(pos.size());
  double smin = std::numeric_limits<double>::infinity(), smax = -smin, tmin = smin, tmax = -smin, hmin = smin,
         hmax = -smin;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    local[i] = frame.toLocal(pos[i]);
    hmin = std::min(hmin, local[i].z());
    hmax = std::max(hmax, local[i].z());
    localNormals[i] = Eigen::Vector3d(nrm[i].dot(frame.a), nrm[i].dot(frame.b), nrm[i].dot(frame.n));
    smin = std::min(smin, local[i].x());
    smax = std::max(smax, local[i].x());
    tmin = std::min(tmin, local[i].y());
    tmax = std::max(tmax, local[i].y());
  }
  detail::RegionRasterParams rp;
  rp.pointSpacing = std::max(pointSpacing, 1e-5);
  rp.holeRadius = std::max(holeRadius, 2.0 * pointSpacing);
  rp.maxHoleArea = spot * spot;
  rp.margin = spot;
  rp.clearanceReach = 0.5 * spot;
  rp.voteWidthLimit = 0.5 * spot;  // outline features down to the spot's radius
  rp.cell = std::clamp(0.5 * pointSpacing, 1e-4, 5e-4);
  const double gridArea = (smax - smin + 2 * rp.margin) * (tmax - tmin + 2 * rp.margin);
  rp.cell = std::max(rp.cell, std::sqrt(gridArea / 4e6));  // at most about 4 million cells
  // The points around: those within two spots of the region's box (in the plane and in height; farther
  // ones neither bound its raster nor lie near a disk).
  auto nearby = [&](std::span<const SurfacePoint> pts) {
    std::vector<Eigen::Vector3d> out;
    for (const SurfacePoint& p : pts) {
      if (!p.x.allFinite()) continue;
      const Eigen::Vector3d l = frame.toLocal(p.x.cast<double>());
      if (l.x() < smin - 2 * spot || l.x() > smax + 2 * spot || l.y() < tmin - 2 * spot || l.y() > tmax + 2 * spot ||
          l.z() < hmin - 2 * spot || l.z() > hmax + 2 * spot) {
        continue;
      }
      out.push_back(l);
    }
    return out;
  };
  const std::vector<Eigen::Vector3d> otherLocal = nearby(around.bounding), sharedLocal = nearby(around.shared);
  PreparedRegion out;
  out.frame = frame;
  out.raster = std::make_unique<RegionRaster>(local, localNormals, otherLocal, sharedLocal, rp);
  out.fits = acceptanceMap(frame, *out.raster, around.placed, spot * (1.0 + params.spacingMargin), 0.5 * spot, disk,
                           params.disksInside);
  return out;
}

/// The lattice at the orientation and phase that hold the most shots. Per orientation (rows turned by an
/// angle in the region's plane), phaseSteps^2 phases (row 0's position across, its first site's along) are
/// ranked, and finer ones around the best few; the best exactPhases of all orientations are grown.
Candidate searchLattice(const PreparedRegion& region, std::span<const double> angles,
                        const std::function<bool(const LatticeSite&)>& accepted, const ShotLayoutParams& params,
                        int exactPhases) {
  const RegionFrame& frame = region.frame;
  const RegionRaster& raster = *region.raster;
  const std::vector<std::uint8_t>& fits = region.fits;
  const double spot = params.spotDiameter;
  const bool hex = params.pattern == ShotPattern::Hex;
  const double step = spot * (1.0 + params.spacingMargin);
  const double pitch = hex ? std::sqrt(3.0) / 2 * step : step;
  auto lattice = [&](double angle, double phaseS, double phaseT) {
    detail::LatticeParams lp;
    lp.step = step;
    lp.hexagonal = hex;
    lp.phaseS = phaseS;
    lp.phaseT = phaseT;
    lp.angle = angle;
    return detail::growLattice(frame, raster, lp);
  };
  auto grow = [&](double angle, double phaseS, double phaseT) {
    Candidate c;
    c.angle = angle;
    c.phaseS = phaseS;
    c.phaseT = phaseT;
    // Sites whose disk may be shot and that keep a step from the sites kept before them (the lattice's
    // defects on curved skin can bring two closer).
    SpacingGrid kept(step);
    for (const std::vector<LatticeSite>& row : lattice(angle, phaseS, phaseT)) {
      std::vector<LatticeSite> good;
      for (const LatticeSite& site : row) {
        ++c.sites;
        if (!accepted(site) || kept.anyWithin(site.x, spot * (1 - 1e-9))) continue;
        kept.insert(site.x);
        good.push_back(site);
      }
      c.accepted += good.size();
      if (!good.empty()) c.rows.push_back(std::move(good));
    }
    return c;
  };

  // Phase search. Growing a lattice per phase is costly, so the phases are ranked on one lattice (grown at
  // phase 0) shifted across the raster: a phase scores the shifted sites that land on a cell where a shot
  // would be accepted. Near its seed a lattice grown from a shifted seed is that shifted lattice; farther
  // out on curved skin the two drift apart, so the best few phases are then grown exactly and the one
  // holding most shots wins (ties: the better ranked), which does not depend on the number of threads.
  // Shifting the seed by an arc length shifts every site by about that arc length along the surface, so in
  // the raster's parameters each site moves by the shift scaled by the surface's slope there.
  struct Ranked {
    double angle;
    Eigen::Vector2d phase;  ///< the seed's shift in arc length (along, across the rows)
    Eigen::Vector2d seed;   ///< the same in the raster's parameters
    std::size_t score;
  };
  std::vector<Ranked> fineRanked;
  for (const double angle : angles) {
    const Eigen::Vector2d along(std::cos(angle), std::sin(angle)), across(-along.y(), along.x());
    struct BaseSite {
      Eigen::Vector2d st, stretch;  ///< parameters; d(arc length)/d(parameter) along and across the rows there
    };
    auto stretchAt = [&](double s, double t) {
      const double e = 2 * raster.cell();
      const double hs = (raster.height(s + e, t) - raster.height(s - e, t)) / (2 * e);
      const double ht = (raster.height(s, t + e) - raster.height(s, t - e)) / (2 * e);
      const double ha = hs * along.x() + ht * along.y(), hc = hs * across.x() + ht * across.y();
      return Eigen::Vector2d(std::sqrt(1 + ha * ha), std::sqrt(1 + hc * hc));
    };
    // The parameters a phase (arc lengths along and across the rows) moves a point with this stretch by.
    auto shift = [&](const Eigen::Vector2d& phase, const Eigen::Vector2d& stretch) -> Eigen::Vector2d {
      return phase.x() / stretch.x() * along + phase.y() / stretch.y() * across;
    };
    const Eigen::Vector2d seedStretch = stretchAt(0, 0);
    std::vector<BaseSite> base;
    for (const std::vector<LatticeSite>& row : lattice(angle, 0, 0)) {
      for (const LatticeSite& site : row) base.push_back({{site.s, site.t}, stretchAt(site.s, site.t)});
    }
    auto rank = [&](const std::vector<Eigen::Vector2d>& trialPhases) {
      std::vector<Ranked> ranked(trialPhases.size());
      for (std::size_t k = 0; k < trialPhases.size(); ++k) {
        std::size_t n = 0;
        for (const BaseSite& b : base) {
          const Eigen::Vector2d q = b.st + shift(trialPhases[k], b.stretch);
          const auto cell = raster.cellAt(q.x(), q.y());
          if (cell && fits[*cell]) ++n;
        }
        ranked[k] = {angle, trialPhases[k], shift(trialPhases[k], seedStretch), n};
      }
      std::stable_sort(ranked.begin(), ranked.end(),
                       [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
      return ranked;
    };
    const int phases = params.phaseSteps;
    std::vector<Eigen::Vector2d> coarse;
    for (int i = 0; i < phases; ++i) {
      for (int j = 0; j < phases; ++j) coarse.emplace_back(step * i / phases, pitch * j / phases);
    }
    const std::vector<Ranked> coarseRanked = rank(coarse);
    // A finer search (a quarter of the coarse step) around the best few coarse phases.
    std::vector<Eigen::Vector2d> fine;
    for (std::size_t c = 0; c < std::min<std::size_t>(params.refinedPhases, coarseRanked.size()); ++c) {
      for (int i = -2; i <= 2; ++i) {
        for (int j = -2; j <= 2; ++j) {
          fine.push_back(coarseRanked[c].phase +
                         Eigen::Vector2d(step * i / (4.0 * phases), pitch * j / (4.0 * phases)));
        }
      }
    }
    const std::vector<Ranked> ranked = rank(fine);
    fineRanked.insert(fineRanked.end(), ranked.begin(), ranked.end());
  }
  // The orientations' phases ranked together (ties: the earlier orientation).
  std::stable_sort(fineRanked.begin(), fineRanked.end(),
                   [](const Ranked& a, const Ranked& b) { return a.score > b.score; });
  std::vector<Ranked> trials;
  for (const Ranked& f : fineRanked) {
    if (trials.size() == static_cast<std::size_t>(exactPhases)) break;
    const bool repeated = std::any_of(trials.begin(), trials.end(), [&](const Ranked& t) {
      return t.angle == f.angle && (t.phase - f.phase).norm() < 1e-12;
    });
    if (!repeated) trials.push_back(f);
  }
  std::vector<Candidate> results(trials.size());
#pragma omp parallel for schedule(dynamic)
  for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(trials.size()); ++k) {
    const Ranked& t = trials[static_cast<std::size_t>(k)];
    results[static_cast<std::size_t>(k)] = grow(t.angle, t.seed.x(), t.seed.y());
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < results.size(); ++k) {
    if (results[k].accepted > results[best].accepted) best = k;
  }
  return std::move(results[best]);
}

}  // namespace

const char* toString(ShotPattern pattern) {
  return pattern == ShotPattern::Hex ? "hex" : "s-path";
}

Expected<RegionShotLayout> layoutShots(std::span<const SurfacePoint> region, std::span<const SurfacePoint> others,
                                       const ShotLayoutParams& params) {
  RegionSurroundings around;
  around.bounding = others;
  return layoutShotsWithin(region, around, params);
}

Expected<RegionShotLayout> layoutShotsWithin(std::span<const SurfacePoint> region, const RegionSurroundings& around,
                                             const ShotLayoutParams& params) {
  const double spot = params.spotDiameter;
  if (!std::isfinite(spot) || spot <= 0) return makeError(ErrorCode::InvalidArgument, "shot layout: spot must be > 0");
  if (!(params.normalRadius >= 0) || params.rimSamples < 4 || params.phaseSteps < 1 || params.phaseSteps > 64 ||
      params.exactPhases < 1 || params.hexExactPhases < 1 || params.refinedPhases < 1 ||
      !(params.spacingMargin >= 0 && params.spacingMargin < 0.5)) {
    return makeError(ErrorCode::InvalidArgument,
                     "shot layout: normal radius, rim samples, phase steps or spacing margin invalid");
  }
  if (region.size() < 10) {
    return makeError(ErrorCode::Degenerate,
                     "shot layout: the region has " + std::to_string(region.size()) + " points (at least 10 needed)");
  }
  std::vector<Eigen::Vector3d> pos(region.size()), nrm(region.size());
  Eigen::Vector3d meanNormal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < region.size(); ++i) {
    pos[i] = region[i].x.cast<double>();
    nrm[i] = region[i].n.cast<double>();
    if (!pos[i].allFinite()) return makeError(ErrorCode::InvalidArgument, "shot layout: a region point is not finite");
    if (!nrm[i].allFinite() || nrm[i].squaredNorm() < 0.25) {
      return makeError(ErrorCode::InvalidArgument, "shot layout: region point " + std::to_string(i) +
                                                       " has no valid normal (estimate normals first)");
    }
    nrm[i].normalize();
    meanNormal += nrm[i];
  }
  const RegionFrame paper = chooseFrame(pos, meanNormal);
  RegionShotLayout out;
  {
    double smin = std::numeric_limits<double>::infinity(), smax = -smin, tmin = smin, tmax = -smin;
    for (const Eigen::Vector3d& p : pos) {
      const Eigen::Vector3d l = paper.toLocal(p);
      smin = std::min(smin, l.x());
      smax = std::max(smax, l.x());
      tmin = std::min(tmin, l.y());
      tmax = std::max(tmax, l.y());
    }
    if (smax - smin < spot || tmax - tmin < spot) {
      return makeError(ErrorCode::Degenerate, "shot layout: the region (" + std::to_string((smax - smin) * 1e3) +
                                                  " x " + std::to_string((tmax - tmin) * 1e3) +
                                                  " mm) is smaller than one spot");
    }
  }
  const PointIndex regionIndex(pos);
  out.pointSpacing = medianSpacing(regionIndex, pos);
  out.holeRadius = std::max(params.supportTolerance, samplingHoleRadius(regionIndex, pos, nrm, out.pointSpacing));

  SpacingGrid placed(spot * (1.0 + params.spacingMargin));
  for (const LayoutShot& p : around.placed) {
    if (!p.position.allFinite())
      return makeError(ErrorCode::InvalidArgument, "shot layout: a placed shot is not finite");
    placed.insert(p.position);
  }
  const DiskPattern disk(params.rimSamples);
  const PreparedRegion prepared =
      prepareRegion(paper, pos, nrm, around, out.pointSpacing, out.holeRadius, disk, params);
  const RegionFrame& frame = prepared.frame;
  const RegionRaster& raster = *prepared.raster;

  // The paper's orientation (rows along the longer extent); the hexagonal layout also tries the lattice
  // turned by 15, 30 and 45 degrees (30 is the rows across: the lattice repeats every 60) and keeps the
  // one that holds most shots.
  std::vector<double> angles{0.0};
  if (params.pattern == ShotPattern::Hex) {
    for (const double deg : {15.0, 30.0, 45.0}) angles.push_back(deg * std::numbers::pi / 180.0);
  }
  struct Oriented {
    double angle = 0;
    Candidate lattice;
    std::size_t gapShots = 0, rimShots = 0;
    std::size_t total() const { return lattice.accepted + gapShots + rimShots; }
  };
  const double step = spot * (1.0 + params.spacingMargin);
  // The hexagonal layout also tries a chain of disks along the rim (rim_chain.hpp), filled inwards, and
  // keeps it where it holds more shots (on narrow or ragged regions such as the upper lip).
  const PlacedNearby nearby(frame, raster, around.placed, step);
  auto accept = [&](const LatticeSite& site) {
    return !nearby.anyWithin(site, step) && diskAccepted(frame, raster, site, 0.5 * spot, disk, params.disksInside);
  };
  std::vector<std::vector<LatticeSite>> rim;
  std::size_t rimSites = 0;
  if (params.pattern == ShotPattern::Hex && params.rimChain) {
    detail::RimChainParams rp;
    rp.step = step;
    rim = detail::rimChain(frame, raster, prepared.fits, accept, rp);
    for (const std::vector<LatticeSite>& chain : rim) rimSites += chain.size();
  }
  // The lattice's rows (or the sites inside the rim's chain), the chain and the disks that still fit.
  auto complete = [&](Oriented o, bool withRim) {
    RowJoiner rows(raster, o.lattice.rows, step);
    if (withRim) {
      // A rim site next to the inner sites joins their row; runs of sites away from them are rows of their own.
      for (const std::vector<LatticeSite>& chain : rim) {
        std::vector<LatticeSite> run;
        for (const LatticeSite& site : chain) {
          if (rows.joinNear(site)) {
            if (!run.empty()) rows.appendRow(std::move(run));
            run.clear();
          } else {
            run.push_back(site);
          }
        }
        if (!run.empty()) rows.appendRow(std::move(run));
      }
      o.rimShots = rimSites;
    }
    if (params.fillGaps) o.gapShots = fillGaps(frame, raster, rows, step, 0.5 * spot, placed, disk, params);
    rows.sortRows({std::cos(o.angle), std::sin(o.angle)});
    return o;
  };
  Oriented chosen;
  chosen.lattice = searchLattice(prepared, angles, accept, params,
                                 params.pattern == ShotPattern::Hex ? params.hexExactPhases : params.exactPhases);
  chosen.angle = chosen.lattice.angle;
  chosen = complete(std::move(chosen), false);
  // The rim's chain filled inwards, nearest the region's edge first, by disks that each touch two placed
  // before them (rows across the orientation that served best without it).
  if (!rim.empty()) {
    std::vector<LatticeSite> seeds;
    for (const std::vector<LatticeSite>& chain : rim) seeds.insert(seeds.end(), chain.begin(), chain.end());
    Oriented o;
    o.angle = chosen.angle;
    o.lattice.angle = chosen.angle;
    o.lattice.rows = detail::growFront(frame, raster, seeds, step, chosen.angle, accept,
                                       [&](const LatticeSite& q) { return raster.edgeDistance(q.s, q.t); });
    for (const std::vector<LatticeSite>& row : o.lattice.rows) o.lattice.accepted += row.size();
    o.lattice.sites = o.lattice.accepted;
    o = complete(std::move(o), true);
    if (o.total() > chosen.total()) chosen = std::move(o);
  }
  if (params.pattern == ShotPattern::Hex && params.relax) {
    std::vector<LatticeSite*> sites;
    for (std::vector<LatticeSite>& row : chosen.lattice.rows) {
      for (LatticeSite& site : row) sites.push_back(&site);
    }
    detail::RelaxationParams rp;
    rp.step = step;
    const std::vector<LatticeSite> added = detail::relaxAndInsert(frame, raster, prepared.fits, sites, accept, rp);
    for (const LatticeSite& q : added) joinInPlace(chosen.lattice.rows, q);
    out.relaxedShots = added.size();
  }
  const Oriented* best = &chosen;
  out.rowDirection = (std::cos(best->angle) * frame.a + std::sin(best->angle) * frame.b).normalized();
  out.stackDirection = frame.n.cross(out.rowDirection);
  out.area = static_cast<double>(raster.regionCells()) * raster.cell() * raster.cell();
  out.candidates = best->lattice.sites;
  out.rejectedOutside = best->lattice.sites - best->lattice.accepted;

  out.gapShots = best->gapShots;
  out.rimShots = best->rimShots;

  // S order; normals from the averaging kernel; no two disks nearer than a spot along the surface.
  const double minDistance = spot * (1.0 - 1e-9);
  bool forward = true;
  for (const std::vector<LatticeSite>& row : best->lattice.rows) {
    std::vector<LayoutShot> shots;
    for (const LatticeSite& site : row) {
      const double kernel = params.normalRadius > 0 ? params.normalRadius : 0.5 * spot;
      const auto normal =
          shotNormal(regionIndex, nrm, site.x, kernel, std::max(kernel, 3.0 * out.pointSpacing), frame.n);
      if (!normal) {
        ++out.rejectedOffSkin;
        continue;
      }
      shots.push_back({site.x, *normal, out.rows});
    }
    if (!forward) std::reverse(shots.begin(), shots.end());
    forward = !forward;
    std::size_t keptInRow = 0;
    for (const LayoutShot& shot : shots) {
      bool clear = !placed.anyWithin(shot.position, minDistance);
      for (const LayoutShot& kept : out.shots) {
        if (!clear) break;
        if ((kept.position - shot.position).squaredNorm() < 1.1 * spot * spot &&
            surfaceDistance(kept.position, kept.normal, shot.position, shot.normal) < minDistance) {
          clear = false;
          break;
        }
      }
      if (!clear) {
        ++out.rejectedSpacing;
        continue;
      }
      out.shots.push_back(shot);
      ++keptInRow;
    }
    if (keptInRow > 0) ++out.rows;
  }
  return out;
}

}  // namespace skinlaser
