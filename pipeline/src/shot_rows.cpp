#include "shot_rows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinlaser::detail {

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
std::size_t fillGaps(const RegionFrame& frame, const RegionRaster& raster, RowJoiner& rows, double step,
                     const std::function<bool(const LatticeSite&)>& accept) {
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
    if (rows.anyWithin(q, step * (1 - 1e-9)) || !accept(q)) continue;
    rows.join(q);
    ++added;
  }
  return added;
}

}  // namespace skinlaser::detail
