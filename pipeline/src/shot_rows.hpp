#pragma once
// The layout's rows: the lattice's rows, joined by the sites added off the lattice (the rim's chain, the
// disks filled into gaps, the relaxation's), each row then visited in order along it.
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <functional>
#include <vector>

#include "region_raster.hpp"
#include "site_bins.hpp"
#include "surface_lattice.hpp"

namespace skinlaser::detail {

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
      if (std::find(m_ordered.begin(), m_ordered.end(), k) == m_ordered.end()) sortAlong(m_rows[k], along);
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
  SiteBins m_bins;               ///< indices into m_placed
  std::vector<Placed> m_placed;  ///< every site of the rows, with its row
};

/// Puts a site into the row of the site nearest to it (the first row when there is none), next to that
/// site on the side that lengthens the row's path least.
void joinInPlace(std::vector<std::vector<LatticeSite>>& rows, const LatticeSite& q);

/// Disks that fit where the lattice left room (along ragged edges, at the lattice's defects): candidates on
/// a sub-grid of the region (an eighth of a step), nearest the region's edge first, each taken if
/// `accept` takes (its disk lies on the region, clear of the shots placed before) and it is at least one step
/// from every site. Returns how many were added.
std::size_t fillGaps(const RegionFrame& frame, const RegionRaster& raster, RowJoiner& rows, double step,
                     const std::function<bool(const LatticeSite&)>& accept);

}  // namespace skinlaser::detail
