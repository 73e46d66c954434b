#include "region_raster.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace skinlaser::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Cells without a value take the value of the nearest cell with one (breadth-first, 4-neighbour).
void fillFromNearest(std::vector<float>& v, int cols, int rows) {
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::isfinite(v[i])) queue.push_back(i);
  }
  if (queue.empty()) {
    std::fill(v.begin(), v.end(), 0.0f);
    return;
  }
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    const int c = static_cast<int>(i % static_cast<std::size_t>(cols));
    const int r = static_cast<int>(i / static_cast<std::size_t>(cols));
    const int dc[4] = {1, -1, 0, 0}, dr[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int cc = c + dc[k], rr = r + dr[k];
      if (cc < 0 || rr < 0 || cc >= cols || rr >= rows) continue;
      const std::size_t j =
          static_cast<std::size_t>(rr) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(cc);
      if (std::isfinite(v[j])) continue;
      v[j] = v[i];
      queue.push_back(j);
    }
  }
}

/// Calls f(index, ds, dt, d2) for every cell centre within `reach` of (s, t), ds/dt from the point to the centre.
template <class F>
void forCellsNear(double s, double t, double reach, double s0, double t0, double cell, int cols, int rows, F&& f) {
  const int c0 = std::max(0, static_cast<int>(std::floor((s - reach - s0) / cell)));
  const int c1 = std::min(cols - 1, static_cast<int>(std::floor((s + reach - s0) / cell)));
  const int r0 = std::max(0, static_cast<int>(std::floor((t - reach - t0) / cell)));
  const int r1 = std::min(rows - 1, static_cast<int>(std::floor((t + reach - t0) / cell)));
  const double reach2 = reach * reach;
  for (int r = r0; r <= r1; ++r) {
    const double dt = t0 + (r + 0.5) * cell - t;
    for (int c = c0; c <= c1; ++c) {
      const double ds = s0 + (c + 0.5) * cell - s;
      const double d2 = ds * ds + dt * dt;
      if (d2 <= reach2)
        f(static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c), ds, dt, d2);
    }
  }
}

}  // namespace

RegionRaster::RegionRaster(std::span<const Eigen::Vector3d> local, std::span<const Eigen::Vector3d> normals,
                           std::span<const Eigen::Vector3d> others, std::span<const Eigen::Vector3d> shared,
                           const RegionRasterParams& params)
    : m_cell(params.cell) {
  double smin = std::numeric_limits<double>::infinity(), smax = -smin, tmin = smin, tmax = -smin;
  for (const Eigen::Vector3d& p : local) {
    smin = std::min(smin, p.x());
    smax = std::max(smax, p.x());
    tmin = std::min(tmin, p.y());
    tmax = std::max(tmax, p.y());
  }
  m_s0 = smin - params.margin;
  m_t0 = tmin - params.margin;
  m_cols = std::max(1, static_cast<int>(std::ceil((smax - smin + 2 * params.margin) / m_cell)));
  m_rows = std::max(1, static_cast<int>(std::ceil((tmax - tmin + 2 * params.margin) / m_cell)));
  const std::size_t count = static_cast<std::size_t>(m_cols) * static_cast<std::size_t>(m_rows);

  std::vector<float> weight(count, 0.0f), heightSum(count, 0.0f), nearestRegion(count, kInf);
  const double sigma2 = params.pointSpacing * params.pointSpacing;
  const double reachHeight = std::max(2.0 * params.pointSpacing, 1.5 * m_cell);
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Eigen::Vector3d& p = local[i];
    const Eigen::Vector3d& m = normals[i];
    const double nz = std::max(0.2, m.z());
    const double gs = -m.x() / nz, gt = -m.y() / nz;  // the tangent plane's slopes
    forCellsNear(p.x(), p.y(), reachHeight, m_s0, m_t0, m_cell, m_cols, m_rows,
                 [&](std::size_t k, double ds, double dt, double d2) {
                   const double w = std::exp(-d2 / sigma2);
                   heightSum[k] += static_cast<float>(w * (p.z() + gs * ds + gt * dt));
                   weight[k] += static_cast<float>(w);
                   nearestRegion[k] = std::min(nearestRegion[k], static_cast<float>(d2));
                 });
  }
  m_height.assign(count, kInf);
  for (std::size_t k = 0; k < count; ++k) {
    if (weight[k] > 1e-12f) m_height[k] = heightSum[k] / weight[k];
  }
  fillFromNearest(m_height, m_cols, m_rows);

  const double reachMask = 0.5 * params.pointSpacing + 0.5 * m_cell;
  // Nearest squared distance per cell from points of `pts` about on the region's surface.
  auto nearestOf = [&](std::span<const Eigen::Vector3d> pts) {
    std::vector<float> nearest(count, kInf);
    for (const Eigen::Vector3d& o : pts) {
      if (o.x() < m_s0 - reachMask || o.x() > sEnd() + reachMask || o.y() < m_t0 - reachMask ||
          o.y() > tEnd() + reachMask) {
        continue;
      }
      forCellsNear(o.x(), o.y(), reachMask, m_s0, m_t0, m_cell, m_cols, m_rows,
                   [&](std::size_t k, double, double, double d2) {
                     if (std::abs(o.z() - m_height[k]) < params.otherHeightTolerance) {
                       nearest[k] = std::min(nearest[k], static_cast<float>(d2));
                     }
                   });
    }
    return nearest;
  };
  const std::vector<float> nearestOther = nearestOf(others), nearestShared = nearestOf(shared);
  const auto reach2 = static_cast<float>(reachMask * reachMask);
  std::vector<float> notOwn(count), selection(count);
  for (std::size_t k = 0; k < count; ++k) {
    notOwn[k] = std::min(nearestOther[k], nearestShared[k]);
    selection[k] = std::min(nearestRegion[k], nearestShared[k]);
  }
  m_mask = closedMask(nearestRegion, notOwn, reach2, params);
  m_selection = shared.empty() ? m_mask : closedMask(selection, nearestOther, reach2, params);

  m_edge = distanceToOff(m_mask);
  m_selectionEdge = shared.empty() ? m_edge : distanceToOff(m_selection);
}

std::vector<float> RegionRaster::distanceToOff(const std::vector<std::uint8_t>& mask) const {
  cv::Mat on(m_rows, m_cols, CV_8U), edge;
  for (int r = 0; r < m_rows; ++r) {
    for (int c = 0; c < m_cols; ++c) on.at<std::uint8_t>(r, c) = mask[index(c, r)] ? 255 : 0;
  }
  cv::distanceTransform(on, edge, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<float> out(mask.size(), 0.0f);
  for (int r = 0; r < m_rows; ++r) {
    for (int c = 0; c < m_cols; ++c) out[index(c, r)] = static_cast<float>(edge.at<float>(r, c) * m_cell);
  }
  return out;
}

std::vector<std::uint8_t> RegionRaster::closedMask(const std::vector<float>& nearestIn,
                                                   const std::vector<float>& nearestOut, float reach2,
                                                   const RegionRasterParams& params) const {
  cv::Mat mask(m_rows, m_cols, CV_8U), outNearer(m_rows, m_cols, CV_8U);
  for (int r = 0; r < m_rows; ++r) {
    for (int c = 0; c < m_cols; ++c) {
      const std::size_t k = index(c, r);
      const bool out = nearestOut[k] < nearestIn[k];
      outNearer.at<std::uint8_t>(r, c) = out ? 1 : 0;
      mask.at<std::uint8_t>(r, c) = nearestIn[k] <= reach2 && !out ? 255 : 0;
    }
  }
  // Sampling holes closed: dilate then erode by the hole radius, through distance transforms.
  const double close = params.holeRadius / m_cell;
  if (close > 0.5) {
    cv::Mat outside = 255 - mask, distance, distanceIn;
    cv::distanceTransform(outside, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const cv::Mat dilated = distance <= close;  // 255 where within `close` of the region
    cv::distanceTransform(dilated, distanceIn, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    mask = distanceIn > close;
  }
  // Enclosed holes up to maxHoleArea that no outside point lies in are sampling gaps too: filled.
  if (params.maxHoleArea > 0) {
    cv::Mat holes = mask == 0, labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(holes, labels, stats, centroids, 4, CV_32S);
    std::vector<std::uint8_t> fill(static_cast<std::size_t>(n), 0);
    for (int k = 1; k < n; ++k) {
      const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
      const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
      const bool enclosed = x > 0 && y > 0 && x + w < m_cols && y + h < m_rows;
      const double area = stats.at<int>(k, cv::CC_STAT_AREA) * m_cell * m_cell;
      fill[static_cast<std::size_t>(k)] = enclosed && area <= params.maxHoleArea ? 1 : 0;
    }
    for (int r = 0; r < m_rows; ++r) {
      for (int c = 0; c < m_cols; ++c) {
        const auto k = static_cast<std::size_t>(labels.at<int>(r, c));
        if (k > 0 && outNearer.at<std::uint8_t>(r, c) != 0) fill[k] = 0;
      }
    }
    for (int r = 0; r < m_rows; ++r) {
      for (int c = 0; c < m_cols; ++c) {
        if (fill[static_cast<std::size_t>(labels.at<int>(r, c))]) mask.at<std::uint8_t>(r, c) = 255;
      }
    }
  }
  std::vector<std::uint8_t> out(static_cast<std::size_t>(m_cols) * static_cast<std::size_t>(m_rows), 0);
  for (int r = 0; r < m_rows; ++r) {
    for (int c = 0; c < m_cols; ++c) {
      out[index(c, r)] = mask.at<std::uint8_t>(r, c) != 0 && outNearer.at<std::uint8_t>(r, c) == 0 ? 1 : 0;
    }
  }
  return out;
}

std::size_t RegionRaster::regionCells() const {
  return static_cast<std::size_t>(std::count(m_mask.begin(), m_mask.end(), std::uint8_t{1}));
}

}  // namespace skinlaser::detail
