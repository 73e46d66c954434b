#pragma once
// Whether the laser could fire at each planned shot: the zone the tool's three TOF sensors would read at
// the shot's flange pose over the planned cloud (TofRayCaster, classifyZone). The laser fires only in the
// operation zone; where a sensor 35 mm off the beam sees the skin nearer than the band (beside the nose)
// or no skin at all and the others too far, the treatment executive would inhibit the pulse.
//
// The paper's pose (section IV-B) fixes the tool's roll about its beam (alpha = beta_B x gamma), and with it
// where the three sensors' rays meet the skin. The beam, the focus and the spot do not depend on that roll,
// the sensors' readings do: on the nose, where the paper's roll leaves about half the shots outside the
// operation zone, another roll puts a sensor on the ridge and none on the cheek. rollShotsIntoOperationZone
// turns such shots about the beam. Pure.
#include <span>

#include "pipeline/cell_config.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser {

/// Sets PlannedShot::tofZone of every reachable shot at its pose and RegionPlan::outsideOperationZone
/// (unreachable shots are left without a zone). `cloud` is the cloud the plan was made on (its frame is the
/// plan's).
void annotateShotZones(ShotPlan& plan, std::span<const SurfacePoint> cloud, const std::array<TofSensorConfig, 3>& tof,
                       const SafetyConfig& safety, const TofRayParams& params = {});

struct ShotRollParams {
  TofRayParams rays;
  double step = 10.0 * 3.14159265358979323846 / 180.0;  ///< rad between the rolls tried (up to half a turn each way)
};

/// annotateShotZones, and where a reachable shot's zone is not Operation, the tool turned about its beam
/// (through the focus) to the nearest roll at which the sensors read the operation zone and the arm reaches
/// the pose on the branch of the shot before it (checkReachable, as the plan's own shots). Rolls are tried nearest the
/// previous shot's roll first (the paper's, 0, for a region's first shot), so consecutive shots keep one roll and the
/// wrist turns seldom; a shot that follows a turned one keeps its roll while the zone allows. A shot that no roll
/// brings into the operation zone keeps its pose and its zone. Sets PlannedShot::beamRoll, pose and joints of the
/// turned shots, and RegionPlan::rolled. Regions are independent (each starts at the paper's roll).
void rollShotsIntoOperationZone(ShotPlan& plan, std::span<const SurfacePoint> cloud,
                                const std::array<TofSensorConfig, 3>& tof, const SafetyConfig& safety,
                                const ShotRollParams& params = {});

/// Reachable shots of the plan outside the operation zone (after annotateShotZones).
std::size_t shotsOutsideOperationZone(const ShotPlan& plan);

}  // namespace skinlaser
