#include "worker/plan_task.hpp"

#include <cstdio>

#include "pipeline/cell_plan_params.hpp"
#include "pipeline/paper_spath.hpp"
#include "pipeline/shot_zones.hpp"

namespace skinlaser::app {

Expected<PlannedRegions> planRegions(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                                     bool hasNormals, const PlanTaskParams& params) {
  if (auto ok = validate(params.laser, params.config.laser.limits); !ok)
    return makeError(ErrorCode::InvalidArgument, "plan: " + ok.error().message);
  if (!hasNormals) return makeError(ErrorCode::InvalidArgument, "plan: the cloud has no normals (estimate them first)");
  if (params.regions.empty()) return makeError(ErrorCode::InvalidArgument, "plan: no region selected");
  ShotPlanParams sp = shotPlanParamsFor(params.config, params.laser, params.pattern);
  sp.disksCrossSeams = params.disksCrossSeams;
  auto plan = planShots(points, labels, params.regions, sp);
  if (!plan) return makeError(plan.error().code, "plan: " + plan.error().message);

  PlannedRegions out;
  out.info.pattern = params.pattern;
  out.info.spotDiameter = params.laser.spotDiameter;
  out.info.repetitionRate = params.laser.repetitionRate;
  out.info.disksCrossSeams = params.disksCrossSeams;
  out.info.source = params.source;
  if (params.pattern == ShotPattern::SPath && params.T_B_C_frontal) {
    PaperSPathParams pp;
    pp.spotDiameter = params.laser.spotDiameter;
    pp.T_B_C = *params.T_B_C_frontal;
    for (const RegionPlan& r : plan->regions) {
      std::vector<SurfacePoint> inside;
      for (std::size_t i = 0; i < labels.size() && i < points.size(); ++i) {
        if (labels[i] == r.region) inside.push_back(points[i]);
      }
      auto path = planPaperSPath(inside, pp);
      out.info.paperPaths.push_back(path ? std::move(*path) : PaperSPath{});
    }
  }
  out.plan = std::move(*plan);
  if (params.paperRoll) {
    annotateShotZones(out.plan, points, params.config.endEffector.tof, params.config.safety);
  } else {
    rollShotsIntoOperationZone(out.plan, points, params.config.endEffector.tof, params.config.safety);
  }
  bool any = false;
  for (const RegionPlan& r : out.plan.regions) any = any || !r.error;
  if (!any) return makeError(ErrorCode::Degenerate, "plan: no region could be planned");
  return out;
}

std::vector<std::string> describePlan(const PlannedRegions& planned, const LaserParams& laser) {
  std::vector<std::string> lines;
  char line[256];
  for (const RegionPlan& r : planned.plan.regions) {
    if (r.error) {
      std::snprintf(line, sizeof line, "%-12s error: %s", r.name.c_str(), r.error->message.c_str());
    } else {
      std::snprintf(line, sizeof line,
                    "%-12s %5zu shots  Phi %5.1f %%  overlap %.2f %%  unreachable %zu  outside the TOF operation zone "
                    "%zu (%zu turned about the beam)  %.1f s",
                    r.name.c_str(), r.shots.size(), 100 * r.coverage.coveredFraction, 100 * r.coverage.overlapFraction,
                    r.unreachable, r.outsideOperationZone, r.rolled, r.treatmentTime);
    }
    lines.emplace_back(line);
  }
  std::snprintf(line, sizeof line,
                "all          Phi %5.1f %%  overlap %.2f %%  (%s, spot %.1f mm, %.0f Hz, tool speed <= %.0f mm/s)",
                100 * planned.plan.coverage.coveredFraction, 100 * planned.plan.coverage.overlapFraction,
                toString(planned.info.pattern), 1e3 * laser.spotDiameter, laser.repetitionRate,
                1e3 * laser.maxToolSpeed());
  lines.emplace_back(line);
  return lines;
}

}  // namespace skinlaser::app
