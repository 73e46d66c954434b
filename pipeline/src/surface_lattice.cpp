#include "surface_lattice.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <span>
#include <utility>

#include "site_bins.hpp"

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

/// The next row of the square lattice on the side `side` (+1: increasing t) of `row` (sorted by s, at least
/// two sites).
std::vector<LatticeSite> nextRow(const Surface& surface, const std::vector<LatticeSite>& row, double step,
                                 double side) {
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

  const double across = std::sqrt(2.0) * step;
  std::vector<LatticeSite> out;
  for (std::size_t j = 0; j + 1 < parents.size(); ++j) {
    const LatticeSite& p = parents[j];
    const LatticeSite& q = parents[j + 1];
    if ((q.x - p.x).norm() > 1.99 * step) continue;  // no apex between parents this far apart
    const Eigen::Vector2d d = direction(p, q);
    const Eigen::Vector2d perp = side * Eigen::Vector2d(-d.y(), d.x());
    const Eigen::Vector2d guess = Eigen::Vector2d(p.s, p.t) + step * perp;
    // Straight across from p (sqrt 2 steps from q).
    auto site = surface.atDistances(p, step, q, across, guess.x(), guess.y());
    if (!site) continue;
    const Eigen::Vector2d v(site->s - p.s, site->t - p.t);
    if (side * (d.x() * v.y() - d.y() * v.x()) <= 0) continue;  // converged to the wrong side
    // The parent it stays one step from when it has to slide along the row.
    const LatticeSite& anchor = p;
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

/// A front grown from `seeds`: each candidate is a point one step from two sites placed before it (on either
/// side of them, by Newton's method from their equilateral apex); the candidate with the least key is
/// placed when it is still a step from every site, and adds the candidates over it and each site less than
/// two steps from it. Each site carries a row number: the mean of its two sites' plus its offset across
/// (`across`, in the parameters) in row pitches, so that on a plane the rows are the lattice's.
std::vector<std::pair<LatticeSite, double>> frontSites(const Surface& surface, const RegionRaster& raster,
                                                       std::span<const std::pair<LatticeSite, double>> seeds,
                                                       double step, const Eigen::Vector2d& across,
                                                       const std::function<bool(const LatticeSite&)>& accept,
                                                       const std::function<double(const LatticeSite&)>& key) {
  const double pitch = std::sqrt(3.0) / 2 * step;
  std::vector<std::pair<LatticeSite, double>> placed;
  SiteBins bins(raster, step);
  auto clear = [&](const LatticeSite& q, double within) {
    return !bins.anyNear(q.s, q.t, within, [&](int k) {
      return (placed[static_cast<std::size_t>(k)].first.x - q.x).squaredNorm() < within * within;
    });
  };
  struct Candidate {
    double key;
    LatticeSite site;
    double row;
    bool operator<(const Candidate& o) const { return key > o.key; }  // the least key on top
  };
  std::priority_queue<Candidate> queue;
  // Half a step^2 per site bounds what the grid can hold: the front stops there whatever happens.
  const std::size_t maxSites = static_cast<std::size_t>((raster.sEnd() - raster.sBegin()) *
                                                        (raster.tEnd() - raster.tBegin()) / (0.5 * step * step)) +
                               seeds.size() + 16;
  std::vector<int> near;  // the sites near the one placed (one buffer for every site)
  auto place = [&](const LatticeSite& q, double row) {
    near.clear();
    bins.forEachNear(q.s, q.t, 1.99 * step, [&](int k) {
      if ((placed[static_cast<std::size_t>(k)].first.x - q.x).norm() < 1.99 * step) near.push_back(k);
    });
    bins.insert(static_cast<int>(placed.size()), q.s, q.t);
    placed.push_back({q, row});
    for (const int k : near) {
      const auto& [p, pRow] = placed[static_cast<std::size_t>(k)];
      const Eigen::Vector2d d = direction(p, q), perp(-d.y(), d.x());
      const Eigen::Vector2d mid(0.5 * (p.s + q.s), 0.5 * (p.t + q.t));
      const double height = std::sqrt(std::max(0.0, step * step - 0.25 * (p.x - q.x).squaredNorm()));
      for (const double side : {1.0, -1.0}) {
        const Eigen::Vector2d guess = mid + side * height * perp;
        // A guess on a site already placed would solve for that site again.
        const LatticeSite g = surface.at(guess.x(), guess.y());
        if (!surface.inGrid(g) || !clear(g, 0.5 * step)) continue;
        auto site = surface.atDistances(p, step, q, step, guess.x(), guess.y());
        if (!site || !surface.inGrid(*site)) continue;
        const Eigen::Vector2d v(site->s - mid.x(), site->t - mid.y());
        if (side * perp.dot(v) <= 0) continue;  // converged to the other side
        if (!clear(*site, step * kNearStep) || !accept(*site)) continue;
        const double off =
            v.norm() > 0 ? v.normalized().dot(across) * (site->x - 0.5 * (p.x + q.x)).norm() / pitch : 0.0;
        queue.push({key(*site), *site, 0.5 * (pRow + row) + off});
      }
    }
  };
  for (const auto& [site, row] : seeds) place(site, row);
  while (!queue.empty() && placed.size() < maxSites) {
    const Candidate c = queue.top();
    queue.pop();
    if (clear(c.site, step * kNearStep)) place(c.site, c.row);
  }
  return placed;
}

/// The sites grouped by their rows (rounded), rows in order across and each in order along `along`.
std::vector<std::vector<LatticeSite>> rowsOf(std::span<const std::pair<LatticeSite, double>> sites,
                                             const Eigen::Vector2d& along) {
  std::map<long, std::vector<LatticeSite>> byRow;
  for (const auto& [site, row] : sites) byRow[std::lround(row)].push_back(site);
  std::vector<std::vector<LatticeSite>> rows;
  for (auto& [index, row] : byRow) {
    sortAlong(row, along);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::vector<std::vector<LatticeSite>> growLattice(const RegionFrame& frame, const RegionRaster& raster,
                                                  const LatticeParams& params) {
  const Surface surface(frame, raster);
  const double step = params.step;
  const double dx = std::cos(params.angle), dy = std::sin(params.angle);
  if (params.hexagonal) {
    // Row 0's first two sites seed the front, which grows nearest the seed first (a disk on the surface).
    const Eigen::Vector2d along(dx, dy), across(-dy, dx);
    const LatticeSite seed = surface.at(params.phaseS, params.phaseT);
    if (!surface.inGrid(seed)) return {};
    std::vector<std::pair<LatticeSite, double>> seeds{{seed, 0.0}};
    const LatticeSite second = surface.along(seed, dx, dy, step);
    if (surface.inGrid(second)) seeds.push_back({second, 0.0});
    const auto sites = frontSites(
        surface, raster, seeds, step, across, [](const LatticeSite&) { return true; },
        [&](const LatticeSite& q) { return (q.x - seed.x).squaredNorm(); });
    return rowsOf(sites, along);
  }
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
    r = nextRow(surface, r, step, -1.0);
    if (!r.empty()) below.push_back(r);
  }
  for (std::vector<LatticeSite> r = row0; r.size() >= 2 && above.size() < maxRows;) {
    r = nextRow(surface, r, step, 1.0);
    if (!r.empty()) above.push_back(r);
  }
  std::vector<std::vector<LatticeSite>> rows(below.rbegin(), below.rend());
  if (!row0.empty()) rows.push_back(row0);
  rows.insert(rows.end(), above.begin(), above.end());
  return rows;
}

std::vector<std::vector<LatticeSite>> growFront(const RegionFrame& frame, const RegionRaster& raster,
                                                std::span<const LatticeSite> seeds, double step, double angle,
                                                const std::function<bool(const LatticeSite&)>& accept,
                                                const std::function<double(const LatticeSite&)>& key) {
  const Surface surface(frame, raster);
  const Eigen::Vector2d along(std::cos(angle), std::sin(angle)), across(-along.y(), along.x());
  std::vector<std::pair<LatticeSite, double>> withRows;
  for (const LatticeSite& q : seeds) withRows.push_back({q, 0.0});
  auto sites = frontSites(surface, raster, withRows, step, across, accept, key);
  sites.erase(sites.begin(), sites.begin() + static_cast<std::ptrdiff_t>(seeds.size()));
  // Rows by the sites' position across (seeds along a rim have no rows to pass on).
  const double pitch = std::sqrt(3.0) / 2 * step;
  for (auto& [q, row] : sites) row = (q.s * across.x() + q.t * across.y()) / pitch;
  return rowsOf(sites, along);
}

void sortAlong(std::vector<LatticeSite>& row, const Eigen::Vector2d& along) {
  std::stable_sort(row.begin(), row.end(), [&](const LatticeSite& a, const LatticeSite& b) {
    return a.s * along.x() + a.t * along.y() < b.s * along.x() + b.t * along.y();
  });
}

Eigen::Vector3d surfaceNormal(const RegionFrame& frame, const RegionRaster& raster, double s, double t) {
  const double e = 2 * raster.cell();
  const double hs = (raster.height(s + e, t) - raster.height(s - e, t)) / (2 * e);
  const double ht = (raster.height(s, t + e) - raster.height(s, t - e)) / (2 * e);
  return (frame.n - hs * frame.a - ht * frame.b).normalized();
}

}  // namespace skinlaser::detail
