#include "surface_lattice.hpp"

#include <Eigen/LU>
#include <cmath>
#include <optional>

namespace skinlaser::detail {

namespace {

class Surface {
 public:
  Surface(const RegionFrame& frame, const RegionRaster& raster) : m_frame(frame), m_raster(raster) {}

  LatticeSite at(double s, double t) const { return {s, t, m_frame.toWorld(s, t, m_raster.height(s, t))}; }
  bool inGrid(const LatticeSite& p) const { return m_raster.inGrid(p.s, p.t); }

  /// The point one chord `d` from `from` along the parameter-space direction (ds, dt) (unit): the root of
  /// chord(u) - d for the parameter distance u in (0, d] (the chord over a parameter distance d is at least
  /// d), by the secant method kept inside the bracket (bisecting when a step would leave it), to a part in
  /// 1e11 of d.
  LatticeSite along(const LatticeSite& from, double ds, double dt, double d) const {
    auto excess = [&](double u) { return (at(from.s + u * ds, from.t + u * dt).x - from.x).norm() - d; };
    double lo = 0, hi = d, gLo = -d, gHi = excess(d);
    double u = hi, g = gHi;
    int replaced = 0;  // the end the last step replaced: -1 lo, +1 hi
    for (int i = 0; i < 60 && std::abs(g) > 1e-11 * d && hi - lo > 1e-13 * d; ++i) {
      double next = lo - gLo * (hi - lo) / (gHi - gLo);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      u = next;
      g = excess(u);
      // Illinois: where the same end is replaced twice in a row, the other end's value is halved, so that the
      // secant does not creep towards the root from one side.
      if (g < 0) {
        if (replaced == -1) gHi *= 0.5;
        lo = u;
        gLo = g;
        replaced = -1;
      } else {
        if (replaced == 1) gLo *= 0.5;
        hi = u;
        gHi = g;
        replaced = 1;
      }
    }
    return at(from.s + u * ds, from.t + u * dt);
  }

  /// The point at distance d1 from p1 and d2 from p2, found by Newton's method from the guess (s, t).
  std::optional<LatticeSite> atDistances(const LatticeSite& p1, double d1, const LatticeSite& p2, double d2, double s,
                                         double t) const {
    for (int it = 0;; ++it) {
      const LatticeSite q = at(s, t);
      const Eigen::Vector3d r1 = q.x - p1.x, r2 = q.x - p2.x;
      const Eigen::Vector2d f(r1.squaredNorm() - d1 * d1, r2.squaredNorm() - d2 * d2);
      // Converged when both distances are right to a part in 1e8 (a few tenths of a nanometre).
      if (std::abs(f[0]) < 2e-8 * d1 * d1 && std::abs(f[1]) < 2e-8 * d2 * d2) return q;
      if (it == 30) return std::nullopt;
      // The surface's tangents, by central differences of the height a cell either way (with the slopes of
      // the bilinear patch alone, which jump from cell to cell, the built-in head's lattices came out
      // different and its plan 8 shots short).
      const double e = m_raster.cell();
      const double hs = (m_raster.height(s + e, t) - m_raster.height(s - e, t)) / (2 * e);
      const double ht = (m_raster.height(s, t + e) - m_raster.height(s, t - e)) / (2 * e);
      const Eigen::Vector3d xs = m_frame.a + hs * m_frame.n, xt = m_frame.b + ht * m_frame.n;
      Eigen::Matrix2d j;
      j << 2 * r1.dot(xs), 2 * r1.dot(xt), 2 * r2.dot(xs), 2 * r2.dot(xt);
      const double det = j.determinant();
      if (std::abs(det) < 1e-12 * d1 * d1) return std::nullopt;
      Eigen::Vector2d delta = j.inverse() * f;
      const double len = delta.norm(), cap = 0.5 * std::max(d1, d2);
      if (len > cap) delta *= cap / len;
      s -= delta[0];
      t -= delta[1];
    }
  }

 private:
  const RegionFrame& m_frame;
  const RegionRaster& m_raster;
};

/// Distances this little short of a step count as a step: atDistances places a site to a part in 1e8 of its
/// distances, and a slide or a clearance test at a tighter tolerance fires on its rounding alone (the square
/// lattice then lost about 3 % of its sites on curved skin, slid off their parents and dropped).
constexpr double kNearStep = 1 - 1e-6;

Eigen::Vector2d direction(const LatticeSite& from, const LatticeSite& to) {
  Eigen::Vector2d d(to.s - from.s, to.t - from.t);
  const double n = d.norm();
  return n > 1e-12 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1, 0);
}

/// The next row on the side `side` (+1: increasing t) of `row` (sorted by s, at least two sites).
std::vector<LatticeSite> nextRow(const Surface& surface, const std::vector<LatticeSite>& row, double step,
                                 bool hexagonal, double side) {
  std::vector<LatticeSite> parents;
  parents.reserve(row.size() + 2);
  const Eigen::Vector2d left = direction(row[1], row[0]), right = direction(row[row.size() - 2], row.back());
  parents.push_back(surface.along(row.front(), left.x(), left.y(), step));
  parents.insert(parents.end(), row.begin(), row.end());
  parents.push_back(surface.along(row.back(), right.x(), right.y(), step));
  // A hole in the row (neighbours two or more steps apart, where no site could be placed) would leave a hole
  // in every row after it: the missing parents are put back, one step apart along the row.
  {
    std::vector<LatticeSite> mended{parents.front()};
    for (std::size_t j = 1; j < parents.size(); ++j) {
      const LatticeSite& q = parents[j];
      for (int k = 0; k < 8 && (q.x - mended.back().x).norm() > 1.99 * step; ++k) {
        const Eigen::Vector2d d = direction(mended.back(), q);
        mended.push_back(surface.along(mended.back(), d.x(), d.y(), step));
      }
      mended.push_back(q);
    }
    parents = std::move(mended);
  }

  const double across = hexagonal ? step : std::sqrt(2.0) * step;
  std::vector<LatticeSite> out;
  for (std::size_t j = 0; j + 1 < parents.size(); ++j) {
    const LatticeSite& p = parents[j];
    const LatticeSite& q = parents[j + 1];
    if ((q.x - p.x).norm() > 1.99 * step) continue;  // no apex between parents this far apart
    const Eigen::Vector2d d = direction(p, q);
    const Eigen::Vector2d perp = side * Eigen::Vector2d(-d.y(), d.x());
    const Eigen::Vector2d guess =
        hexagonal ? Eigen::Vector2d(0.5 * (p.s + q.s), 0.5 * (p.t + q.t)) + (std::sqrt(3.0) / 2 * step) * perp
                  : Eigen::Vector2d(p.s, p.t) + step * perp;
    // Hexagonal: the apex over p and q; square: straight across from p (sqrt 2 steps from q).
    auto site = surface.atDistances(p, step, q, across, guess.x(), guess.y());
    if (!site) continue;
    const Eigen::Vector2d v(site->s - p.s, site->t - p.t);
    if (side * (d.x() * v.y() - d.y() * v.x()) <= 0) continue;  // converged to the wrong side
    // The parent it stays one step from when it has to slide along the row.
    const LatticeSite& anchor = hexagonal ? q : p;
    if (!out.empty() && (site->x - out.back().x).norm() < step * kNearStep) {
      const LatticeSite& last = out.back();
      const Eigen::Vector2d g = Eigen::Vector2d(site->s, site->t) + 0.25 * step * direction(last, *site);
      auto slid = surface.atDistances(last, step, anchor, step, g.x(), g.y());
      if (!slid || direction(last, *slid).dot(d) <= 0) continue;
      bool clear = true;
      for (std::size_t k = (j > 0 ? j - 1 : 0); k < std::min(parents.size(), j + 3); ++k) {
        if ((slid->x - parents[k].x).norm() < step * kNearStep) clear = false;
      }
      if (!clear) continue;
      site = slid;
    }
    out.push_back(*site);
  }
  std::vector<LatticeSite> kept;
  for (const LatticeSite& s : out) {
    if (surface.inGrid(s)) kept.push_back(s);
  }
  return kept;
}

}  // namespace

std::vector<std::vector<LatticeSite>> growLattice(const RegionFrame& frame, const RegionRaster& raster,
                                                  const LatticeParams& params) {
  const Surface surface(frame, raster);
  const double step = params.step;
  const double dx = std::cos(params.angle), dy = std::sin(params.angle);
  std::vector<LatticeSite> row0;
  {
    std::vector<LatticeSite> leftward;
    LatticeSite p = surface.at(params.phaseS, params.phaseT);
    for (LatticeSite q = p; surface.inGrid(q); q = surface.along(q, -dx, -dy, step)) leftward.push_back(q);
    row0.assign(leftward.rbegin(), leftward.rend());
    if (!row0.empty()) {
      for (LatticeSite q = surface.along(p, dx, dy, step); surface.inGrid(q); q = surface.along(q, dx, dy, step)) {
        row0.push_back(q);
      }
    }
  }
  // Rows advance at least half a step each: the grid's diagonal bounds their number.
  const auto maxRows =
      static_cast<std::size_t>(std::hypot(raster.sEnd() - raster.sBegin(), raster.tEnd() - raster.tBegin()) /
                               (0.5 * step)) +
      2;
  std::vector<std::vector<LatticeSite>> below, above;
  for (std::vector<LatticeSite> r = row0; r.size() >= 2 && below.size() < maxRows;) {
    r = nextRow(surface, r, step, params.hexagonal, -1.0);
    if (!r.empty()) below.push_back(r);
  }
  for (std::vector<LatticeSite> r = row0; r.size() >= 2 && above.size() < maxRows;) {
    r = nextRow(surface, r, step, params.hexagonal, 1.0);
    if (!r.empty()) above.push_back(r);
  }
  std::vector<std::vector<LatticeSite>> rows(below.rbegin(), below.rend());
  if (!row0.empty()) rows.push_back(row0);
  rows.insert(rows.end(), above.begin(), above.end());
  return rows;
}

Eigen::Vector3d surfaceNormal(const RegionFrame& frame, const RegionRaster& raster, double s, double t) {
  const double e = 2 * raster.cell();
  const double hs = (raster.height(s + e, t) - raster.height(s - e, t)) / (2 * e);
  const double ht = (raster.height(s, t + e) - raster.height(s, t - e)) / (2 * e);
  return (frame.n - hs * frame.a - ht * frame.b).normalized();
}

}  // namespace skinlaser::detail
