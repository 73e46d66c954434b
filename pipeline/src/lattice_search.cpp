#include "lattice_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spacing_grid.hpp"

namespace skinlaser::detail {

/// The region rasterised in its frame from its points (in the world) and those around it, with the
/// acceptance map.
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
  RegionRasterParams rp;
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
    LatticeParams lp;
    lp.step = step;
    lp.hexagonal = hex;
    lp.phaseS = phaseS;
    lp.phaseT = phaseT;
    lp.angle = angle;
    return growLattice(frame, raster, lp);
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

}  // namespace skinlaser::detail
