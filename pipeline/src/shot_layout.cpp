#include "pipeline/shot_layout.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "lattice_search.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/surface_distance.hpp"
#include "region_raster.hpp"
#include "rim_chain.hpp"
#include "shot_disk.hpp"
#include "shot_relaxation.hpp"
#include "shot_rows.hpp"
#include "site_bins.hpp"
#include "surface_lattice.hpp"

namespace skinlaser {

namespace {

using detail::Candidate;
using detail::DiskPattern;
using detail::LatticeSite;
using detail::RegionFrame;
using detail::RegionRaster;
using detail::RowJoiner;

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

  for (const LayoutShot& p : around.placed) {
    if (!p.position.allFinite())
      return makeError(ErrorCode::InvalidArgument, "shot layout: a placed shot is not finite");
  }
  const DiskPattern disk(params.rimSamples);
  const detail::PreparedRegion prepared =
      detail::prepareRegion(paper, pos, nrm, around, out.pointSpacing, out.holeRadius, disk, params);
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
    return !nearby.anyWithin(site, step) &&
           detail::diskAccepted(frame, raster, site, 0.5 * spot, disk, params.disksInside);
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
    if (params.fillGaps) o.gapShots = detail::fillGaps(frame, raster, rows, step, accept);
    rows.sortRows({std::cos(o.angle), std::sin(o.angle)});
    return o;
  };
  Oriented chosen;
  chosen.lattice =
      detail::searchLattice(prepared, angles, accept, params,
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
    for (const LatticeSite& q : added) detail::joinInPlace(chosen.lattice.rows, q);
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
  const double minDistance = spot * (1.0 - 1e-9), nearKept = std::sqrt(1.1) * spot;
  detail::SiteBins kept(raster, nearKept);  // the shots kept so far, by their sites
  bool forward = true;
  for (const std::vector<LatticeSite>& row : best->lattice.rows) {
    // The row's sites on the skin with their normals (a shot at each: position the site's).
    std::vector<std::pair<const LatticeSite*, Eigen::Vector3d>> onSkin;
    for (const LatticeSite& site : row) {
      const double kernel = params.normalRadius > 0 ? params.normalRadius : 0.5 * spot;
      const auto normal =
          detail::shotNormal(regionIndex, nrm, site.x, kernel, std::max(kernel, 3.0 * out.pointSpacing), frame.n);
      if (!normal) {
        ++out.rejectedOffSkin;
        continue;
      }
      onSkin.emplace_back(&site, *normal);
    }
    if (!forward) std::reverse(onSkin.begin(), onSkin.end());
    forward = !forward;
    std::size_t keptInRow = 0;
    for (const auto& [site, normal] : onSkin) {
      const bool clear = !nearby.anyWithin(*site, minDistance) && !kept.anyNear(site->s, site->t, nearKept, [&](int k) {
        const LayoutShot& other = out.shots[static_cast<std::size_t>(k)];
        return (other.position - site->x).squaredNorm() < nearKept * nearKept &&
               surfaceDistance(other.position, other.normal, site->x, normal) < minDistance;
      });
      if (!clear) {
        ++out.rejectedSpacing;
        continue;
      }
      kept.insert(static_cast<int>(out.shots.size()), site->s, site->t);
      out.shots.push_back({site->x, normal, out.rows});
      ++keptInRow;
    }
    if (keptInRow > 0) ++out.rows;
  }
  return out;
}

}  // namespace skinlaser
