#include "pipeline/coverage.hpp"

#include <Eigen/Geometry>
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

/// q unit-disk samples of equal area each: a sunflower (Vogel) spiral, radius sqrt((k + 1/2) / q) at k
/// golden angles.
std::vector<Eigen::Vector2d> diskPattern(int q) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(q));
  for (int k = 0; k < q; ++k) {
    const double rho = std::sqrt((k + 0.5) / q), phi = k * golden;
    out.emplace_back(rho * std::cos(phi), rho * std::sin(phi));
  }
  return out;
}

Expected<void> checkAreaNeighbors(std::span<const SurfacePoint> region, int neighbors) {
  if (neighbors < 3) return makeError(ErrorCode::InvalidArgument, "coverage: at least 3 neighbours for the area");
  if (region.size() <= static_cast<std::size_t>(neighbors)) {
    return makeError(ErrorCode::Degenerate, "coverage: the region has " + std::to_string(region.size()) +
                                                " points, too few to estimate its area");
  }
  return {};
}

/// estimatePointAreas on the region's positions and their index (checked before).
std::vector<double> areasFromNeighbours(std::span<const SurfacePoint> region,
                                        const std::vector<Eigen::Vector3d>& positions, const PointIndex& index,
                                        int neighbors) {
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

}  // namespace

Expected<std::vector<double>> estimatePointAreas(std::span<const SurfacePoint> region, int neighbors) {
  if (auto c = checkRegion(region); !c) return tl::unexpected(c.error());
  if (auto c = checkAreaNeighbors(region, neighbors); !c) return tl::unexpected(c.error());
  const std::vector<Eigen::Vector3d> positions = positionsOf(region);
  return areasFromNeighbours(region, positions, PointIndex(positions), neighbors);
}

Expected<CoverageResult> evaluateCoverage(std::span<const SurfacePoint> region, std::span<const ShotDisk> shots,
                                          const CoverageParams& params, std::span<const double> pointAreas,
                                          std::span<const SurfacePoint> others) {
  if (!std::isfinite(params.spotDiameter) || params.spotDiameter <= 0) {
    return makeError(ErrorCode::InvalidArgument, "coverage: the spot diameter must be positive");
  }
  if (params.diskSamples < 16 || !(params.regionReach > 0)) {
    return makeError(ErrorCode::InvalidArgument, "coverage: at least 16 samples per disk and a positive reach");
  }
  if (auto c = checkRegion(region); !c) return tl::unexpected(c.error());
  for (std::size_t i = 0; i < shots.size(); ++i) {
    if (!shots[i].position.allFinite() || !shots[i].normal.allFinite() || shots[i].normal.squaredNorm() < 0.25) {
      return makeError(ErrorCode::InvalidArgument, "coverage: shot " + std::to_string(i) + " is not finite");
    }
  }
  const std::vector<Eigen::Vector3d> positions = positionsOf(region);
  const PointIndex regionIndex(positions);
  std::vector<double> estimated;
  if (pointAreas.empty()) {
    if (auto c = checkAreaNeighbors(region, params.areaNeighbors); !c) return tl::unexpected(c.error());
    estimated = areasFromNeighbours(region, positions, regionIndex, params.areaNeighbors);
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
  const PointIndex shotIndex(centres);
  const double r = 0.5 * params.spotDiameter;

  // The region's area and its largest gap, from its points.
  std::vector<Eigen::Vector3d> normals(region.size());
  for (std::size_t i = 0; i < region.size(); ++i) normals[i] = region[i].n.cast<double>().normalized();
  double area = 0, gap = 0;
#pragma omp parallel for schedule(static) reduction(+ : area) reduction(max : gap)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(region.size()); ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Eigen::Vector3d& x = positions[u];
    const Eigen::Vector3d& n = normals[u];
    area += pointAreas[u];
    // Inside a disk: the nearest shot's (most often), else another's within the radius.
    const auto nearest = shotIndex.nearestPoint(x);
    const auto covers = [&](const ShotDisk& s) {
      return s.normal.dot(n) > 0 && surfaceDistance(s.position, s.normal, x, n) <= r;
    };
    bool inside = false;
    if (nearest && nearest->distance2 <= r * r) {
      inside = covers(shots[nearest->index]);
      if (!inside) {
        for (const Neighbor& nb : shotIndex.withinRadius(x, r)) {
          if (covers(shots[nb.index])) {
            inside = true;
            break;
          }
        }
      }
    }
    if (!inside) {
      const double d = nearest ? std::sqrt(nearest->distance2) : std::numeric_limits<double>::infinity();
      gap = std::max(gap, std::max(0.0, d - r));
    }
  }

  // The covered area, from each disk's own samples: a sample counts when it lies over the region (a region
  // point within its reach, facing the disk's side, and no point of the skin around nearer), by 1 / m where
  // m disks cover it (the m disks' samples there add up to its area once), for the overlap too when m >= 2.
  // The samples are spread evenly over the disk whatever the region's sampling, so a sparse or uneven cloud
  // adds no bias when the shots follow its points (as the s-path's kernel means do).
  std::vector<double> reach(region.size());
  for (std::size_t i = 0; i < region.size(); ++i) {
    reach[i] = params.regionReach * std::sqrt(std::max(0.0, pointAreas[i]) / std::numbers::pi);
  }
  double maxReach = 0;
  {
    std::vector<double> sorted = reach;
    const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
    std::nth_element(sorted.begin(), mid, sorted.end());
    const double cap = 3.0 * *mid;
    for (double& c : reach) {
      c = std::min(c, cap);
      maxReach = std::max(maxReach, c);
    }
  }
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& x : positions) box.extend(x);
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(r + maxReach);
  box = Eigen::AlignedBox3d(box.min() - margin, box.max() + margin);
  std::vector<Eigen::Vector3d> otherPositions, otherNormals;
  for (const SurfacePoint& o : others) {  // those within a disk's reach of the region
    if (!o.x.allFinite() || !box.contains(o.x.cast<double>())) continue;
    otherPositions.push_back(o.x.cast<double>());
    otherNormals.push_back(o.n.allFinite() ? Eigen::Vector3d(o.n.cast<double>()) : Eigen::Vector3d::Zero());
  }
  const PointIndex otherIndex(otherPositions);
  const std::vector<Eigen::Vector2d> pattern = diskPattern(params.diskSamples);
  const double sampleArea = std::numbers::pi * r * r / static_cast<double>(pattern.size());
  // The region point whose skin a disk's sample y lies over: within its reach and facing the disk (normal
  // m). Away from other points the first such point; near them the nearest, and none where one of them
  // (facing the disk: one facing away lies on the far side of a thin feature) is nearer still.
  const auto skinUnder = [&](const Eigen::Vector3d& y, const Eigen::Vector3d& m, const std::vector<Neighbor>& near,
                             const std::vector<Neighbor>& nearOthers) -> const Neighbor* {
    const Neighbor* owner = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Neighbor& nb : near) {
      const double d2 = (positions[nb.index] - y).squaredNorm(), c = reach[nb.index];
      if (d2 < best && d2 <= c * c && normals[nb.index].dot(m) > 0) {
        if (nearOthers.empty()) return &nb;
        best = d2;
        owner = &nb;
      }
    }
    for (const Neighbor& nb : nearOthers) {
      if (owner && otherNormals[nb.index].dot(m) >= 0 && (otherPositions[nb.index] - y).squaredNorm() < best) {
        return nullptr;
      }
    }
    return owner;
  };
  double covered = 0, overlapped = 0;
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : covered, overlapped)
  for (std::ptrdiff_t jj = 0; jj < static_cast<std::ptrdiff_t>(shots.size()); ++jj) {
    const auto j = static_cast<std::size_t>(jj);
    const ShotDisk& s = shots[j];
    if (!box.contains(s.position)) continue;
    const std::vector<Neighbor> near = regionIndex.withinRadius(s.position, r + maxReach);
    if (near.empty()) continue;
    std::vector<std::size_t> neighbours;  // the disks that may reach over this one
    for (const Neighbor& nb : shotIndex.withinRadius(s.position, 2 * r * (1 + 1e-6))) {
      if (nb.index != j) neighbours.push_back(nb.index);
    }
    // Near a seam (another point within reach of the disk) a sample is the region's only where a region
    // point is nearer to it than every other point.
    const std::vector<Neighbor> nearOthers =
        otherPositions.empty() ? std::vector<Neighbor>{} : otherIndex.withinRadius(s.position, r + maxReach);
    const Eigen::Vector3d m = s.normal.normalized();
    const Eigen::Vector3d u = m.unitOrthogonal(), v = m.cross(u);
    double once = 0, twice = 0;
    for (const Eigen::Vector2d& d : pattern) {
      const Eigen::Vector3d y = s.position + r * (d.x() * u + d.y() * v);
      const Neighbor* owner = skinUnder(y, m, near, nearOthers);
      if (!owner) continue;
      // The sample on the owner's tangent plane, along the disk's normal.
      const Eigen::Vector3d& np = normals[owner->index];
      const double along = m.dot(np);
      const Eigen::Vector3d onSkin =
          along > 0.2 ? Eigen::Vector3d(y + m * ((positions[owner->index] - y).dot(np) / along)) : y;
      int hits = 1;
      for (const std::size_t k : neighbours) {
        const ShotDisk& o = shots[k];
        if (o.normal.dot(np) > 0 && surfaceDistance(o.position, o.normal, onSkin, np) <= r) ++hits;
      }
      once += 1.0 / hits;
      if (hits >= 2) twice += 1.0 / hits;
    }
    covered += once * sampleArea;
    overlapped += twice * sampleArea;
  }
  covered = std::min(covered, area);
  overlapped = std::min(overlapped, covered);
  out.area = area;
  out.coveredFraction = area > 0 ? covered / area : 0.0;
  out.overlapFraction = area > 0 ? overlapped / area : 0.0;
  out.largestGap = gap;
  return out;
}

}  // namespace skinlaser
