#pragma once
// The plan task of the worker layer: shots and tool poses over the selected regions of a labelled cloud
// (pipeline/shot_plan.hpp) with the cell's tool and a validated laser setting, plus, for the S-path
// pattern, the paper's S-path through each region seen from the scan's frontal camera (what plan.json
// keeps as its waypoints). `skinlaser plan` and `skinlaser demo` run it; its lines are what they print.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cell_config.hpp"
#include "pipeline/laser_params.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser::app {

struct PlanTaskParams {
  CellConfig config;
  LaserParams laser;  ///< validated against config.laser.limits before planning
  ShotPattern pattern = ShotPattern::Hex;
  bool disksCrossSeams = false;
  /// Keep the paper's roll about the beam (no turn into the TOF operation zone: shot_zones.hpp).
  bool paperRoll = false;
  std::vector<FaceRegion> regions;    ///< to plan, in this order
  std::string source;                 ///< what the cloud came from (plan.json's "source")
  std::optional<Pose> T_B_C_frontal;  ///< the scan's frontal camera: the paper's S-paths are planned in its view
};

struct PlannedRegions {
  ShotPlan plan;
  PlanJsonInfo info;  ///< what writePlanJson needs beside the plan
};

/// Fails on an invalid laser setting (the validator's reason), points without normals, or when no
/// selected region could be planned at all (each region's own failure stays in its RegionPlan).
Expected<PlannedRegions> planRegions(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                                     bool hasNormals, const PlanTaskParams& params);

/// One line per region (shots, Phi, overlap, unreachable, time, or its error) and one for all of them.
std::vector<std::string> describePlan(const PlannedRegions& planned, const LaserParams& laser);

}  // namespace skinlaser::app
