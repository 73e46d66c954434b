#pragma once
// plan.json: a shot plan as a file any tool can read (format in docs/plan_format.md). Positions in metres
// in the base frame B, unit normals out of the skin, UR pose vectors [x y z rx ry rz] (axis-angle) of the
// flange, joints in radians, with the coverage evaluator's figures per region and over all of them.
#include <optional>
#include <string>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/paper_spath.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser {

struct PlanJsonInfo {
  ShotPattern pattern = ShotPattern::Hex;
  double spotDiameter = 0.004;   ///< m
  double repetitionRate = 10.0;  ///< Hz
  bool disksCrossSeams = false;
  std::string source;  ///< what was planned on (a scan folder or a cloud file)
  /// Per region (in plan order), the paper's S-path through it (planPaperSPath) as its waypoints; a
  /// region without one (or all, when empty) has its shots in visiting order as waypoints.
  std::vector<PaperSPath> paperPaths;
};

std::string planToJson(const ShotPlan& plan, const PlanJsonInfo& info);

struct PlanFile {
  ShotPlan plan;  ///< regions with their shots (positions, normals, flange and focal poses, joints) and figures
  PlanJsonInfo info;
  /// The laser's focal frame in the flange the plan was made with (`laser_tcp`); every shot's T_B_L is
  /// T_B_E * T_E_L. Absent in plans without a reachable shot and in plans written before it was stored
  /// (their shots' T_B_L are then the identity).
  std::optional<Pose> T_E_L;
};

/// Reads a plan.json written by writePlanJson (for display: `skinlaser snapshot --plan`). Errors name the
/// file and what is wrong (not JSON, not a skinlaser-plan, a shot without a finite position or normal).
Expected<PlanFile> readPlanJson(const std::string& path);
/// Writes through a temporary file and a rename, so a reader never sees half a plan.
Expected<void> writePlanJson(const std::string& path, const ShotPlan& plan, const PlanJsonInfo& info);

}  // namespace skinlaser
