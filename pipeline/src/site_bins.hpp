#pragma once
// Indices of points binned on a grid over a region raster's (s, t) plane. Projected distances never exceed
// 3D ones, so the bins within d of a point hold every point within d of it in 3D.
#include <algorithm>
#include <cmath>
#include <vector>

#include "region_raster.hpp"

namespace skinlaser::detail {

/// Points outside the raster fall in its edge bins.
class SiteBins {
 public:
  SiteBins(const RegionRaster& raster, double bin)
      : m_bin(bin),
        m_s0(raster.sBegin()),
        m_t0(raster.tBegin()),
        m_cols(std::max(1, static_cast<int>(std::ceil((raster.sEnd() - m_s0) / bin)))),
        m_rows(std::max(1, static_cast<int>(std::ceil((raster.tEnd() - m_t0) / bin)))),
        m_bins(static_cast<std::size_t>(m_cols) * static_cast<std::size_t>(m_rows)) {}
  void insert(int i, double s, double t) { m_bins[binOf(s, t)].push_back(i); }
  void erase(int i, double s, double t) {
    std::vector<int>& v = m_bins[binOf(s, t)];
    v.erase(std::find(v.begin(), v.end(), i));
  }
  /// Some point of the bins within `reach` of (s, t) for which `hit` holds (stops at the first).
  template <class F>
  bool anyNear(double s, double t, double reach, F&& hit) const {
    const int n = static_cast<int>(std::ceil(reach / m_bin));
    const int c0 = col(s), r0 = row(t);
    for (int r = std::max(0, r0 - n); r <= std::min(m_rows - 1, r0 + n); ++r) {
      for (int c = std::max(0, c0 - n); c <= std::min(m_cols - 1, c0 + n); ++c) {
        for (const int k :
             m_bins[static_cast<std::size_t>(r) * static_cast<std::size_t>(m_cols) + static_cast<std::size_t>(c)]) {
          if (hit(k)) return true;
        }
      }
    }
    return false;
  }
  /// Every point of the bins within `reach` of (s, t) (and some farther), passed to f.
  template <class F>
  void forEachNear(double s, double t, double reach, F&& f) const {
    anyNear(s, t, reach, [&](int k) {
      f(k);
      return false;
    });
  }

 private:
  int col(double s) const { return std::clamp(static_cast<int>(std::floor((s - m_s0) / m_bin)), 0, m_cols - 1); }
  int row(double t) const { return std::clamp(static_cast<int>(std::floor((t - m_t0) / m_bin)), 0, m_rows - 1); }
  std::size_t binOf(double s, double t) const {
    return static_cast<std::size_t>(row(t)) * static_cast<std::size_t>(m_cols) + static_cast<std::size_t>(col(s));
  }
  double m_bin, m_s0, m_t0;
  int m_cols, m_rows;
  std::vector<std::vector<int>> m_bins;
};

}  // namespace skinlaser::detail
