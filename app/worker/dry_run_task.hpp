#pragma once
// The dry run of a plan on the cell's robot (the treatment executive's motion without the laser): the
// laser is never armed and no pulse is requested; the tool visits every reachable shot in the plan's order.
//   1. every move planned and checked first (pipeline/treatment_motion.hpp: approach, shot to shot at no
//      more than the plan's tool speed bound and within the joints' speed and acceleration limits, hops
//      where a straight line cannot be followed, retract, return): a plan that cannot be run safely is
//      refused before the robot moves;
//   2. power on, start the control program, send the moves one by one;
//   3. the last move is back to the scan's start pose; stop the program.
// Each shot reached is counted (`visited`, read by the UI while it runs) with the flange's measured
// distance to its planned position. `cancel` stops the robot (stopL) and ends the program; so does any
// error. The UI never calls this on its own thread.
#include <atomic>
#include <functional>
#include <string>

#include "pipeline/cell_config.hpp"
#include "pipeline/shot_plan.hpp"
#include "pipeline/treatment_motion.hpp"

namespace skinlaser::app {

struct DryRunParams {
  CellConfig config;  ///< the robot (sim.port_offset reaches the simulator) and scan.start_joints_rad
  /// The moves: approach, tool speed between shots (the plan's maxToolSpeed; lower is allowed), joint speeds.
  TreatmentMotionParams motion;
};

/// A dry run on this cell: its joint speeds (scan.joint_speed_rad_per_s, ...) and laser frame in the motion.
DryRunParams dryRunParams(const CellConfig& config);

struct DryRunProgress {
  std::atomic<std::size_t> visited{0};  ///< shots reached so far, over all regions in plan order
  std::atomic<std::size_t> total{0};    ///< reachable shots the run will visit
};

struct DryRunSummary {
  std::size_t visited = 0, skippedUnreachable = 0;
  std::size_t hops = 0;         ///< shot-to-shot lines the robot could not follow straight (treatment_motion.hpp)
  std::size_t slowed = 0;       ///< shot-to-shot moves slowed below the tool speed for the joints' limits
  double maxPositionError = 0;  ///< m, the measured flange vs its planned pose at the shots
  double seconds = 0;
};

Expected<DryRunSummary> runDryRun(const ShotPlan& plan, const DryRunParams& params,
                                  const std::function<void(const std::string&)>& progressLine, DryRunProgress& progress,
                                  const std::atomic<bool>& cancel);

}  // namespace skinlaser::app
