#include "region_raster.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <tuple>

namespace skinlaser::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

bool nearestWithin(const PointIndex& index, const Eigen::Vector3d& x, double r) {
  return index.nearestWithin(x, r).has_value();
}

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

  // Which cells are the region's: where other points lie about on its surface, a Gaussian vote of the points
  // around the cell (a kernel voteScale spacings wide) gives them to the region where its points outweigh
  // the others. On a random sampling the nearest point alone draws a ragged outline (up to half a spacing
  // either side of the true edge), the vote a smooth one through it, and a stray point of another label among
  // the region's does not punch a hole in it. Where no other point is near, the region ends half a spacing
  // (and half a cell) past its outermost points. The vote is a kernel density: each point's unit weight
  // spread bilinearly over the four cells around it, blurred with the kernel exp(-d^2 / w^2) (w = voteScale
  // spacings, at most voteWidthLimit), scaled so that a point on a cell gives it 1. A weight above exp(-4)
  // (a point within 2 w) counts as present.
  const double width = std::min(params.voteScale * params.pointSpacing, params.voteWidthLimit);
  const double kernelCells = width / std::sqrt(2.0) / m_cell;  // its standard deviation, in cells
  auto voteOf = [&](std::span<const Eigen::Vector3d> pts, bool nearSurface) {
    if (pts.empty()) return std::vector<float>(count, 0.0f);  // (no shared neighbours unless disks cross seams)
    cv::Mat weights = cv::Mat::zeros(m_rows, m_cols, CV_32F);
    for (const Eigen::Vector3d& o : pts) {
      const double fc = (o.x() - m_s0) / m_cell - 0.5, fr = (o.y() - m_t0) / m_cell - 0.5;
      if (!(fc > -1 && fr > -1 && fc < m_cols && fr < m_rows)) continue;
      const int c = static_cast<int>(std::floor(fc)), r = static_cast<int>(std::floor(fr));
      const double u = fc - c, v = fr - r;
      if (nearSurface) {
        const auto k = cellAt(o.x(), o.y());
        if (!k || std::abs(o.z() - m_height[*k]) >= params.otherHeightTolerance) continue;
      }
      for (const auto& [dc, dr, w] : {std::tuple{0, 0, (1 - u) * (1 - v)}, std::tuple{1, 0, u * (1 - v)},
                                      std::tuple{0, 1, (1 - u) * v}, std::tuple{1, 1, u * v}}) {
        const int cc = c + dc, rr = r + dr;
        if (cc >= 0 && rr >= 0 && cc < m_cols && rr < m_rows) weights.at<float>(rr, cc) += static_cast<float>(w);
      }
    }
    cv::Mat blurred;
    cv::GaussianBlur(weights, blurred, cv::Size(0, 0), kernelCells, kernelCells, cv::BORDER_CONSTANT);
    blurred *= 2 * std::numbers::pi * kernelCells * kernelCells;
    return std::vector<float>(blurred.begin<float>(), blurred.end<float>());
  };
  const std::vector<float> regionVote = voteOf(local, false), otherVote = voteOf(others, true),
                           sharedVote = voteOf(shared, true);
  const auto present = static_cast<float>(std::exp(-4.0));
  const double reachMask = 0.5 * params.pointSpacing + 0.5 * m_cell;
  const auto reach2 = static_cast<float>(reachMask * reachMask);
  // Per cell: the region (with its shared neighbours for the selection) supported there, and outvoted there.
  auto decide = [&](bool withShared, std::vector<std::uint8_t>& supported, std::vector<std::uint8_t>& outvoted) {
    supported.assign(count, 0);
    outvoted.assign(count, 0);
    for (std::size_t k = 0; k < count; ++k) {
      const float in = regionVote[k] + (withShared ? sharedVote[k] : 0.0f);
      const float out = otherVote[k] + (withShared ? 0.0f : sharedVote[k]);
      if (out > present) {
        outvoted[k] = out > in ? 1 : 0;
        supported[k] = !outvoted[k] && in > present ? 1 : 0;
      } else {
        supported[k] = nearestRegion[k] <= reach2 || (withShared && sharedVote[k] > present) ? 1 : 0;
      }
    }
  };
  std::vector<std::uint8_t> supported, outvoted;
  decide(false, supported, outvoted);
  m_mask = closedMask(supported, outvoted, params);
  if (shared.empty()) {
    m_selection = m_mask;
  } else {
    decide(true, supported, outvoted);
    m_selection = closedMask(supported, outvoted, params);
  }

  // The other points' clearance from the surface, for the region's cells that one projects near (a disk's
  // centre is always on one).
  m_clearance.assign(count, kInf);
  if (!others.empty()) {
    std::vector<std::uint8_t> free(count, 1);
    for (const Eigen::Vector3d& o : others) {
      if (const auto k = cellAt(o.x(), o.y())) free[*k] = 0;
    }
    const std::vector<float> projected = distanceToOff(free);
    m_others = std::make_unique<const PointIndex>(others);
    const double reach = params.clearanceReach + 2 * m_cell;
#pragma omp parallel for schedule(dynamic, 1024)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(count); ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!m_mask[k] || projected[k] >= reach) continue;
      const double s = cellS(k), t = cellT(k);
      // Nothing nearer than the reach: the reach (otherWithin's bounds hold with it).
      const auto nb = m_others->nearestWithin({s, t, height(s, t)}, reach);
      m_clearance[k] = nb ? static_cast<float>(std::sqrt(nb->distance2)) : static_cast<float>(reach);
    }
  }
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

std::vector<std::uint8_t> RegionRaster::closedMask(const std::vector<std::uint8_t>& supported,
                                                   const std::vector<std::uint8_t>& outvoted,
                                                   const RegionRasterParams& params) const {
  cv::Mat mask(m_rows, m_cols, CV_8U), outNearer(m_rows, m_cols, CV_8U);
  for (int r = 0; r < m_rows; ++r) {
    for (int c = 0; c < m_cols; ++c) {
      const std::size_t k = index(c, r);
      outNearer.at<std::uint8_t>(r, c) = outvoted[k];
      mask.at<std::uint8_t>(r, c) = supported[k] ? 255 : 0;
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

bool RegionRaster::otherWithin(double s, double t, const Eigen::Vector3d& local, double r) const {
  const auto k = cellAt(s, t);
  if (!k) return false;
  if (!m_mask[*k]) return m_others && nearestWithin(*m_others, local, r);  // off the region: not precomputed
  if (!std::isfinite(m_clearance[*k])) return false;
  // The nearest other point is m_clearance from the surface over the cell's centre, which is `e` from
  // `local`: decided by the triangle inequality but where that leaves it open.
  const double cs = cellS(*k), ct = cellT(*k);
  const double e = (local - Eigen::Vector3d(cs, ct, height(cs, ct))).norm(), c = m_clearance[*k];
  if (c - e >= r) return false;
  if (c + e < r) return true;
  return nearestWithin(*m_others, local, r);
}

std::size_t RegionRaster::regionCells() const {
  return static_cast<std::size_t>(std::count(m_mask.begin(), m_mask.end(), std::uint8_t{1}));
}

}  // namespace skinlaser::detail
