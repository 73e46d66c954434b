#pragma once
// Whether the laser could fire at each planned shot: the zone the tool's three TOF sensors would read at
// the shot's flange pose over the planned cloud (TofRayCaster, classifyZone). The laser fires only in the
// operation zone; where a sensor 35 mm off the beam sees the skin nearer than the band (beside the nose)
// or no skin at all and the others too far, the treatment executive would inhibit the pulse. Pure.
#include <span>

#include "pipeline/cell_config.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser {

/// Sets PlannedShot::tofZone of every reachable shot and RegionPlan::outsideOperationZone (unreachable
/// shots are left without a zone). `cloud` is the cloud the plan was made on (its frame is the plan's).
void annotateShotZones(ShotPlan& plan, std::span<const SurfacePoint> cloud, const std::array<TofSensorConfig, 3>& tof,
                       const SafetyConfig& safety, const TofRayParams& params = {});

/// Reachable shots of the plan outside the operation zone (after annotateShotZones).
std::size_t shotsOutsideOperationZone(const ShotPlan& plan);

}  // namespace skinlaser
