#include "pipeline/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "pipeline/point_index.hpp"
#include "pipeline/surface_distance.hpp"

namespace skinlaser {

namespace {

std::vector<Eigen::Vector3d> positionsOf(std::span<const SurfacePoint> points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const SurfacePoint& p : points) out.push_back(p.x.cast<double>());
  return out;
}

Expected<void> checkRegion(std::span<const SurfacePoint> region) {
  if (region.empty()) return makeError(ErrorCode::Degenerate, "coverage: the region has no points");
  for (std::size_t i = 0; i < region.size(); ++i) {
    if (!region[i].x.allFinite()) {
      return makeError(ErrorCode::InvalidArgument, "coverage: region point " + std::to_string(i) + " is not finite");
    }
    if (!region[i].n.allFinite() || region[i].n.squaredNorm() < 0.25) {
      return makeError(ErrorCode::InvalidArgument,
                       "coverage: region point " + std::to_string(i) + " has no valid normal");
    }
  }
  return {};
}

}  // namespace

Expected<std::vector<double>> estimatePointAreas(std::span<const SurfacePoint> region, int neighbors) {
  if (auto c = checkRegion(region); !c) return tl::unexpected(c.error());
  if (neighbors < 3) return makeError(ErrorCode::InvalidArgument, "coverage: at least 3 neighbours for the area");
  if (region.size() <= static_cast<std::size_t>(neighbors)) {
    return makeError(ErrorCode::Degenerate, "coverage: the region has " + std::to_string(region.size()) +
                                                " points, too few to estimate its area");
  }
  const std::vector<Eigen::Vector3d> positions = positionsOf(region);
  const PointIndex index(positions);
  std::vector<double> raw(region.size(), 0.0), areas(region.size(), 0.0);
  std::vector<std::vector<Neighbor>> neighbours(region.size());
  const auto k = static_cast<std::size_t>(neighbors) + 1;  // the point itself comes first
  const double scale = std::numbers::pi / static_cast<double>(neighbors);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(positions.size()); ++i) {
    auto& nn = neighbours[static_cast<std::size_t>(i)];
    nn = index.nearest(positions[static_cast<std::size_t>(i)], k);
    raw[static_cast<std::size_t>(i)] = nn.empty() ? 0.0 : scale * nn.back().distance2;
  }
  // Near the region's edge the k neighbours lie on one side and the raw estimate grows (up to twice the
  // area on a straight edge). Such points are told by the offset of their neighbours' centroid in the
  // tangent plane (0.42 rho_k on a straight edge, about 0.1 rho_k inside); they take the median raw area of
  // their balanced neighbours instead.
  std::vector<std::uint8_t> balanced(region.size(), 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(positions.size()); ++i) {
    const auto& nn = neighbours[static_cast<std::size_t>(i)];
    if (nn.size() < 2) continue;
    const Eigen::Vector3d& x = positions[static_cast<std::size_t>(i)];
    const Eigen::Vector3d n = region[static_cast<std::size_t>(i)].n.cast<double>().normalized();
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const Neighbor& nb : nn) m += positions[nb.index] - x;
    m /= static_cast<double>(nn.size());
    m -= m.dot(n) * n;
    balanced[static_cast<std::size_t>(i)] = m.norm() < 0.25 * std::sqrt(nn.back().distance2) ? 1 : 0;
  }
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(positions.size()); ++i) {
    const auto u = static_cast<std::size_t>(i);
    areas[u] = raw[u];
    if (balanced[u]) continue;
    std::vector<double> v;
    for (const Neighbor& nb : neighbours[u]) {
      if (balanced[nb.index]) v.push_back(raw[nb.index]);
    }
    if (v.empty()) continue;
    const auto q = static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), v.begin() + q, v.end());
    areas[u] = v[static_cast<std::size_t>(q)];
  }
  return areas;
}

Expected<CoverageResult> evaluateCoverage(std::span<const SurfacePoint> region, std::span<const ShotDisk> shots,
                                          const CoverageParams& params, std::span<const double> pointAreas) {
  if (!std::isfinite(params.spotDiameter) || params.spotDiameter <= 0) {
    return makeError(ErrorCode::InvalidArgument, "coverage: the spot diameter must be positive");
  }
  if (auto c = checkRegion(region); !c) return tl::unexpected(c.error());
  for (std::size_t i = 0; i < shots.size(); ++i) {
    if (!shots[i].position.allFinite() || !shots[i].normal.allFinite() || shots[i].normal.squaredNorm() < 0.25) {
      return makeError(ErrorCode::InvalidArgument, "coverage: shot " + std::to_string(i) + " is not finite");
    }
  }
  std::vector<double> estimated;
  if (pointAreas.empty()) {
    auto a = estimatePointAreas(region, params.areaNeighbors);
    if (!a) return tl::unexpected(a.error());
    estimated = std::move(*a);
    pointAreas = estimated;
  } else if (pointAreas.size() != region.size()) {
    return makeError(ErrorCode::InvalidArgument, "coverage: " + std::to_string(pointAreas.size()) +
                                                     " point areas for " + std::to_string(region.size()) + " points");
  }

  CoverageResult out;
  out.points = region.size();
  out.shots = shots.size();
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(shots.size());
  for (const ShotDisk& s : shots) centres.push_back(s.position);
  const PointIndex index(centres);
  const double r = 0.5 * params.spotDiameter;

  double area = 0, covered = 0, overlapped = 0, gap = 0;
#pragma omp parallel for schedule(static) reduction(+ : area, covered, overlapped) reduction(max : gap)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(region.size()); ++i) {
    const SurfacePoint& p = region[static_cast<std::size_t>(i)];
    const Eigen::Vector3d x = p.x.cast<double>();
    const Eigen::Vector3d n = p.n.cast<double>();
    const double a = pointAreas[static_cast<std::size_t>(i)];
    area += a;
    int hits = 0;
    for (const Neighbor& nb : index.withinRadius(x, r)) {
      const ShotDisk& s = shots[nb.index];
      if (s.normal.dot(n) > 0 && surfaceDistance(s.position, s.normal, x, n) <= r) ++hits;
    }
    if (hits >= 1) covered += a;
    if (hits >= 2) overlapped += a;
    if (hits == 0) {
      const std::vector<Neighbor> nearest = index.nearest(x, 1);
      const double d = nearest.empty() ? std::numeric_limits<double>::infinity() : std::sqrt(nearest[0].distance2);
      gap = std::max(gap, std::max(0.0, d - r));
    }
  }
  out.area = area;
  out.coveredFraction = area > 0 ? covered / area : 0.0;
  out.overlapFraction = area > 0 ? overlapped / area : 0.0;
  out.largestGap = gap;
  return out;
}

}  // namespace skinlaser
