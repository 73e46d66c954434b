#pragma once
// Points hashed on a 3D grid, to find quickly whether a site keeps a given distance from all of them (the
// shot layout's spacing test).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace skinlaser::detail {

/// One key per cube of a 3D grid (21 bits per axis, which wrap beyond +-2^20 cubes).
inline std::int64_t cubeKey(std::int64_t i, std::int64_t j, std::int64_t k) {
  return ((i & 0x1fffff) << 42) | ((j & 0x1fffff) << 21) | (k & 0x1fffff);
}
inline std::int64_t cubeKey(const Eigen::Vector3i& c) {
  return cubeKey(c.x(), c.y(), c.z());
}

class SpacingGrid {
 public:
  /// Queries reach at most `reach`; the cells are twice that, so a query looks at no more than 8 of them.
  explicit SpacingGrid(double reach) : m_cell(2 * reach) {}
  void insert(const Eigen::Vector3d& x) { m_cells[cubeKey(cellOf(x.x()), cellOf(x.y()), cellOf(x.z()))].push_back(x); }
  /// Some stored position is nearer than d (d <= reach).
  bool anyWithin(const Eigen::Vector3d& x, double d) const {
    if (m_cells.empty()) return false;
    for (std::int64_t i = cellOf(x.x() - d); i <= cellOf(x.x() + d); ++i) {
      for (std::int64_t j = cellOf(x.y() - d); j <= cellOf(x.y() + d); ++j) {
        for (std::int64_t k = cellOf(x.z() - d); k <= cellOf(x.z() + d); ++k) {
          const auto it = m_cells.find(cubeKey(i, j, k));
          if (it == m_cells.end()) continue;
          for (const Eigen::Vector3d& p : it->second) {
            if ((p - x).squaredNorm() < d * d) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  std::int64_t cellOf(double v) const { return static_cast<std::int64_t>(std::floor(v / m_cell)); }
  double m_cell;
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> m_cells;
};

}  // namespace skinlaser::detail
