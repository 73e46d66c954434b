#include "pipeline/shot_plan.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>

#include "pipeline/shot_to_shot_move.hpp"
#include "pipeline/surface_distance.hpp"
#include "shot_reachability.hpp"
#include "spacing_grid.hpp"

namespace skinlaser {

namespace {
/// A region's points and what lies around it: the points of the other selected regions are shared (a
/// disk may reach over them) when disks cross seams, bounding otherwise, like every unselected point. Only
/// the points within `reach` of the region's box are kept around it (farther ones are farther than that
/// from every point of the region). Each keeps the cloud's order.
struct RegionPoints {
  std::vector<SurfacePoint> inside, bounding, shared;
};

/// Which points lie near each selected region: bit k of a point's mask is set when it lies within the
/// reach of region k's box (of its finite points), found in one pass over the cloud. (At most 64 regions:
/// there are nine labels.)
struct CloudForSplit {
  std::vector<std::uint64_t> near;
  std::vector<bool> boxEmpty;
  std::array<bool, 256> selected{};  ///< per label value (labels are bytes)
};

CloudForSplit prepareSplit(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                           std::span<const FaceRegion> regions, double reach) {
  CloudForSplit out;
  std::array<Eigen::AlignedBox3f, 256> byLabel;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].x.allFinite()) byLabel[static_cast<std::size_t>(labels[i])].extend(points[i].x);
  }
  std::vector<Eigen::AlignedBox3f> boxes;
  Eigen::AlignedBox3f all;
  const auto margin = Eigen::Vector3f::Constant(static_cast<float>(reach));
  for (const FaceRegion r : regions) {
    out.selected[static_cast<std::size_t>(r)] = true;
    const Eigen::AlignedBox3f& b = byLabel[static_cast<std::size_t>(r)];
    out.boxEmpty.push_back(b.isEmpty());
    boxes.push_back(b.isEmpty() ? b : Eigen::AlignedBox3f(b.min() - margin, b.max() + margin));
    all.extend(boxes.back());
  }
  out.near.assign(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& x = points[i].x;
    if (!all.contains(x)) continue;
    std::uint64_t bits = 0;
    for (std::size_t k = 0; k < boxes.size(); ++k) bits |= static_cast<std::uint64_t>(boxes[k].contains(x)) << k;
    out.near[i] = bits;
  }
  return out;
}

RegionPoints splitAround(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                         const CloudForSplit& cloud, std::size_t k, FaceRegion region, bool disksCrossSeams) {
  RegionPoints out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (labels[i] == region) out.inside.push_back(points[i]);
  }
  if (cloud.boxEmpty[k]) return out;
  const std::uint64_t bit = std::uint64_t{1} << k;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!(cloud.near[i] & bit) || labels[i] == region) continue;
    if (disksCrossSeams && cloud.selected[static_cast<std::size_t>(labels[i])]) {
      out.shared.push_back(points[i]);
    } else {
      out.bounding.push_back(points[i]);
    }
  }
  return out;
}

}  // namespace

Expected<ShotPlan> planShots(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                             std::span<const FaceRegion> regions, const ShotPlanParams& params) {
  if (labels.size() != points.size()) {
    return makeError(ErrorCode::InvalidArgument, "shot plan: " + std::to_string(labels.size()) + " labels for " +
                                                     std::to_string(points.size()) + " points");
  }
  if (regions.empty()) return makeError(ErrorCode::InvalidArgument, "shot plan: no region selected");
  if (!(params.repetitionRate > 0)) return makeError(ErrorCode::InvalidArgument, "shot plan: repetition rate <= 0");
  // The moves along the rows are checked with these (a tool speed of 0 would fail every check, and the plan
  // would tilt beams and hop without a reason that names the cause).
  if (params.checkReachability) {
    if (auto valid = validateMotionParams(params.motion); !valid)
      return makeError(ErrorCode::InvalidArgument, "shot plan: " + valid.error().message);
  }
  const double spot = params.layout.spotDiameter;
  if (regions.size() > 64) return makeError(ErrorCode::InvalidArgument, "shot plan: more than 64 regions selected");
  // Around each region, the points within two and a half spots of its box (the layout keeps those within two
  // spots of the region in its own frame, prepareRegion).
  const CloudForSplit cloud = prepareSplit(points, labels, regions, 2.5 * spot);
  ShotPlan plan;
  // Each region's points, and the points of the skin around it that are not its own (for the coverage).
  std::vector<std::vector<SurfacePoint>> insides(regions.size()), outsides(regions.size());
  std::vector<std::optional<Expected<RegionShotLayout>>> layouts(regions.size());
  auto layoutRegion = [&](std::size_t k, std::span<const LayoutShot> placed) {
    // Nothing may leave the parallel loop below: running out of memory fails this region, not the program.
    try {
      RegionPoints pts = splitAround(points, labels, cloud, k, regions[k], params.disksCrossSeams);
      RegionSurroundings around;
      around.bounding = pts.bounding;
      around.shared = pts.shared;
      around.placed = placed;
      layouts[k] = layoutShotsWithin(pts.inside, around, params.layout);
      insides[k] = std::move(pts.inside);
      outsides[k] = std::move(pts.bounding);
      outsides[k].insert(outsides[k].end(), pts.shared.begin(), pts.shared.end());
    } catch (const std::exception& e) {
      layouts[k] = makeError(ErrorCode::Degenerate, std::string("layout failed: ") + e.what());
      insides[k].clear();
      outsides[k].clear();
    }
  };
  // The order in which the regions' shots are put into the plan: at a seam, a shot nearer than a spot to
  // one put in before goes. With disks crossing seams that is the order the regions are laid out in (each
  // clear of the shots before it); otherwise the smallest region comes first, so that a shot lost at a seam
  // is lost by the region where it covers more of the area.
  std::vector<std::size_t> seamOrder(regions.size());
  std::iota(seamOrder.begin(), seamOrder.end(), std::size_t{0});
  if (!params.disksCrossSeams) {
    // Disks inside their own regions do not depend on one another's shots (each region's raster ends at
    // the seam): the regions are laid out in parallel, the largest first, and the seam check below drops
    // what the rasters' sampling lets through. The result does not depend on the number of threads.
    std::vector<std::size_t> count(regions.size(), 0), order(regions.size());
    for (const FaceRegion label : labels) {
      const auto it = std::find(regions.begin(), regions.end(), label);
      if (it != regions.end()) ++count[static_cast<std::size_t>(it - regions.begin())];
    }
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return count[a] > count[b]; });
    seamOrder.assign(order.rbegin(), order.rend());
#pragma omp parallel for schedule(dynamic, 1)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(order.size()); ++i) {
      layoutRegion(order[static_cast<std::size_t>(i)], {});
    }
  }
  std::vector<LayoutShot> placed;
  // The shots of the regions planned so far, hashed: only a shot with one of them within reach is compared
  // along the surface.
  const double seamReach = std::sqrt(1.1) * spot;
  detail::SpacingGrid planned(seamReach);
  std::vector<RegionPlan> built(regions.size());
  std::vector<const RegionPlan*> before;  // the regions put into the plan so far
  for (const std::size_t k : seamOrder) {
    const FaceRegion r = regions[k];
    RegionPlan rp;
    rp.region = r;
    rp.name = toString(r);
    rp.maxToolSpeed = spot * params.repetitionRate;
    // With disks crossing seams, each region keeps clear of the shots of the regions planned before it.
    if (params.disksCrossSeams) layoutRegion(k, placed);
    const Expected<RegionShotLayout>& layout = *layouts[k];
    if (!layout) {
      rp.error = Error{layout.error().code, rp.name + ": " + layout.error().message};
      built[k] = std::move(rp);
      continue;
    }
    if (params.disksCrossSeams) placed.insert(placed.end(), layout->shots.begin(), layout->shots.end());
    // Seams: a shot nearer than one spot (along the surface) to a shot of a region planned before goes.
    for (const LayoutShot& s : layout->shots) {
      bool clear = true;
      if (planned.anyWithin(s.position, seamReach)) {
        for (const RegionPlan* other : before) {
          for (const PlannedShot& o : other->shots) {
            if ((o.position - s.position).squaredNorm() < seamReach * seamReach &&
                surfaceDistance(o.position, o.normal, s.position, s.normal) < spot * (1 - 1e-6)) {
              clear = false;
              break;
            }
          }
          if (!clear) break;
        }
      }
      if (!clear) {
        ++rp.droppedAtSeams;
        continue;
      }
      PlannedShot shot;
      shot.position = s.position;
      shot.normal = s.normal;
      shot.row = s.row;
      auto pose = toolPoseForShot(s.position, s.normal, params.tool);
      if (!pose) {
        shot.unreachable = pose.error().message;
        ++rp.unreachable;
        rp.shots.push_back(std::move(shot));
        continue;
      }
      shot.pose = *pose;
      rp.shots.push_back(std::move(shot));
    }
    for (std::size_t i = 1; i < rp.shots.size(); ++i) {
      rp.pathLength += (rp.shots[i].position - rp.shots[i - 1].position).norm();
    }
    for (const PlannedShot& shot : rp.shots) planned.insert(shot.position);
    rp.treatmentTime = static_cast<double>(rp.shots.size()) / params.repetitionRate;
    built[k] = std::move(rp);
    before.push_back(&built[k]);
  }
  plan.regions = std::move(built);
  // Each region's joints from the plan's seed, independent of the other regions': in parallel, the
  // regions with the most shots first.
  if (params.checkReachability) {
    std::vector<std::size_t> order(plan.regions.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return plan.regions[a].shots.size() > plan.regions[b].shots.size();
    });
#pragma omp parallel for schedule(dynamic, 1)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(order.size()); ++i) {
      RegionPlan& rp = plan.regions[order[static_cast<std::size_t>(i)]];
      try {  // nothing may leave the parallel loop
        detail::reachRegionShots(rp, params);
      } catch (const std::exception& e) {
        rp.error = Error{ErrorCode::Degenerate, rp.name + ": reachability check failed: " + e.what()};
      }
    }
  }
  // Coverage of each region by every shot of the plan (disks may reach over a seam), and of them all.
  std::vector<ShotDisk> all;
  for (const RegionPlan& rp : plan.regions) {
    for (const PlannedShot& s : rp.shots) all.push_back({s.position, s.normal});
  }
  CoverageParams cp;
  cp.spotDiameter = spot;
  // The regions' points are disjoint: the figures of them all add up from the regions' (the gap: the
  // largest). The regions are evaluated in parallel, the largest first.
  std::vector<std::optional<CoverageResult>> coverage(plan.regions.size());
  std::vector<std::size_t> bySize(plan.regions.size());
  std::iota(bySize.begin(), bySize.end(), std::size_t{0});
  std::stable_sort(bySize.begin(), bySize.end(),
                   [&](std::size_t a, std::size_t b) { return insides[a].size() > insides[b].size(); });
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(bySize.size()); ++i) {
    const std::size_t k = bySize[static_cast<std::size_t>(i)];
    const std::vector<SurfacePoint>& inside = insides[k];
    if (inside.empty()) continue;
    try {  // nothing may leave the parallel loop: a region whose figures fail has none
      std::vector<double> areas;
      if (params.pointArea > 0) areas.assign(inside.size(), params.pointArea);
      // (without a given area per point, the evaluator estimates them)
      if (auto c = evaluateCoverage(inside, all, cp, areas, outsides[k])) coverage[k] = *c;
    } catch (const std::exception&) {
      coverage[k].reset();
    }
  }
  double area = 0, covered = 0, overlapped = 0;
  for (std::size_t k = 0; k < plan.regions.size(); ++k) {
    if (!coverage[k]) continue;
    const CoverageResult& c = *coverage[k];
    plan.regions[k].coverage = c;
    area += c.area;
    covered += c.coveredFraction * c.area;
    overlapped += c.overlapFraction * c.area;
    plan.coverage.points += c.points;
    plan.coverage.largestGap = std::max(plan.coverage.largestGap, c.largestGap);
  }
  plan.coverage.area = area;
  plan.coverage.shots = all.size();
  plan.coverage.coveredFraction = area > 0 ? covered / area : 0.0;
  plan.coverage.overlapFraction = area > 0 ? overlapped / area : 0.0;
  return plan;
}

std::size_t shotCount(const ShotPlan& plan, bool reachableOnly) {
  std::size_t n = 0;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) n += !reachableOnly || s.joints.has_value();
  }
  return n;
}

const PlannedShot* shotAt(const ShotPlan& plan, std::size_t index) {
  for (const RegionPlan& r : plan.regions) {
    if (index < r.shots.size()) return &r.shots[index];
    index -= r.shots.size();
  }
  return nullptr;
}

std::optional<std::size_t> indexOfReachable(const ShotPlan& plan, std::size_t n) {
  std::size_t reachable = 0, index = 0;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& shot : r.shots) {
      if (shot.joints && ++reachable == n) return index;
      ++index;
    }
  }
  return std::nullopt;
}

}  // namespace skinlaser
