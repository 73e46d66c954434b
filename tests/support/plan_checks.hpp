#pragma once
// Checks of a shot plan against the labelled cloud it was made on.
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "pipeline/coverage.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser::test {

/// Shots whose disk (`radius` round the shot, in 3D) holds a point labelled other than the shot's region:
/// skin of another region, or skin outside every region (eyes, brows, lips, the rest of the head).
inline std::size_t shotsCoveringOtherSkin(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                                          const ShotPlan& plan, double radius) {
  std::vector<Eigen::Vector3d> x(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) x[i] = points[i].x.cast<double>();
  const PointIndex index(x);
  std::size_t n = 0;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) {
      for (const Neighbor& nb : index.withinRadius(s.position, radius * (1 - 1e-6))) {
        if (labels[nb.index] != r.region) {
          ++n;
          break;
        }
      }
    }
  }
  return n;
}

/// Phi of each of the plan's regions measured on another sampling of the same surface (`points`, labelled
/// by segmenting that sampling, each point `pointArea` of surface): the planned disks of every region (they
/// may reach over a seam) against points the planner never saw (the figure on the planning points also
/// carries the error of that sampling, which the layout was made on). In the plan's region order; -1 where
/// the region has no point on this sampling.
inline std::vector<double> coverageOnSampling(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                                              double pointArea, const ShotPlan& plan, double spotDiameter) {
  // Each region's points, and the others within a spot and a centimetre of its box (the evaluator looks no
  // farther than its disks' reach).
  std::vector<std::vector<SurfacePoint>> inside(plan.regions.size()), outside(plan.regions.size());
  std::vector<Eigen::AlignedBox3f> box(plan.regions.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t k = 0; k < plan.regions.size(); ++k) {
      if (labels[i] != plan.regions[k].region) continue;
      inside[k].push_back(points[i]);
      box[k].extend(points[i].x);
    }
  }
  const Eigen::Vector3f margin = Eigen::Vector3f::Constant(static_cast<float>(spotDiameter + 0.01));
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t k = 0; k < plan.regions.size(); ++k) {
      if (labels[i] == plan.regions[k].region || box[k].isEmpty()) continue;
      if (Eigen::AlignedBox3f(box[k].min() - margin, box[k].max() + margin).contains(points[i].x)) {
        outside[k].push_back(points[i]);
      }
    }
  }
  std::vector<ShotDisk> disks;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) disks.push_back({s.position, s.normal});
  }
  CoverageParams cp;
  cp.spotDiameter = spotDiameter;
  std::vector<double> phi;
  for (std::size_t k = 0; k < inside.size(); ++k) {
    const std::vector<double> areas(inside[k].size(), pointArea);
    const auto c = evaluateCoverage(inside[k], disks, cp, areas, outside[k]);
    phi.push_back(c ? c->coveredFraction : -1.0);
  }
  return phi;
}

}  // namespace skinlaser::test
