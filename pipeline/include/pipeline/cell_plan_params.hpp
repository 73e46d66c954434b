#pragma once
// The planner's parameters for a cell and a laser setting: the shot layout's pattern and spot, the tool
// speed bound's repetition rate, and the tool of the cell (laser TCP T_E_L, focal standoff). One place, so
// `skinlaser plan`, `skinlaser demo` and the console plan alike.
#include "pipeline/cell_config.hpp"
#include "pipeline/laser_params.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser {

inline ShotPlanParams shotPlanParamsFor(const CellConfig& config, const LaserParams& laser, ShotPattern pattern) {
  ShotPlanParams params;
  params.layout.pattern = pattern;
  params.layout.spotDiameter = laser.spotDiameter;
  params.repetitionRate = laser.repetitionRate;
  params.tool.T_E_L = config.endEffector.T_E_L;
  params.tool.standoff = config.safety.standoff;
  return params;
}

}  // namespace skinlaser
