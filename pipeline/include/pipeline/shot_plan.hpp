#pragma once
// Plans the laser shots of several regions of one segmented cloud together: each region's layout
// (shot_layout.hpp) is bounded by every point outside it, so disks stay in their own region and shots on
// the two sides of a seam never overlap; a final check over all regions enforces the spot spacing along
// the surface. Every shot gets its tool pose (tool_pose.hpp) and is checked for UR5 reachability, seeded
// with the previous shot's joints so that consecutive shots stay on one arm branch, and the move to it
// from the previous shot of its row as the treatment would make it, a beam tilted a few degrees where
// that makes the shot or the move possible (shot_reachability.hpp); an unreachable shot is kept in the
// plan, marked and counted, never silently dropped. A region that cannot be planned (too
// small, no normals...) gets an error of its own while the others are planned. With disks inside their
// own regions (the default) the regions' layouts do not depend on one another and are computed in
// parallel; with disks crossing seams each region keeps clear of the shots of those planned before it.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pipeline/coverage.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/safety_zone.hpp"
#include "pipeline/shot_layout.hpp"
#include "pipeline/shot_to_shot_move.hpp"
#include "pipeline/tool_pose.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser {

struct ShotPlanParams {
  ShotLayoutParams layout;
  ToolPoseParams tool;
  double repetitionRate = 10.0;  ///< Hz: the tool speed bound is spot * rate (paper: |pi_dot_max| = d_l tau_l)
  Joints seed = {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};  ///< joints the reachability search starts from
  bool checkReachability = true;
  /// rad: a shot whose pose along the normal is unreachable (a wrist singularity where the skin turns
  /// sideways, a joint limit) may have its beam tilted off the normal by up to this, in 1 degree steps;
  /// the spot then stretches by 1 / cos(tilt) along one axis (0.55 % at 6 degrees).
  double maxBeamTilt = 6.0 * 3.14159265358979323846 / 180.0;
  /// The move from each reachable shot to the next, checked as the treatment makes it (planShotToShot,
  /// treatment_motion.hpp; its laser frame is `tool.T_E_L`): where it would pass a wrist singularity or
  /// change the arm's branch (the skin turning sideways through the direction of the wrist's axis), the
  /// next shot's beam is tilted as above, by the smallest tilt that gives a move the arm can follow; where
  /// none does, the shot keeps its pose and the treatment hops to it.
  TreatmentMotionParams motion;
  /// Disks may reach over the seam into another selected region (never out of the selection, never onto
  /// a shot of it): the selection's outline bounds them instead of each region's. Off by default: every
  /// disk stays inside its own region.
  bool disksCrossSeams = false;
  /// m^2 each point stands for, when the cloud was sampled uniformly (0: estimated from the neighbours).
  double pointArea = 0;
};

struct PlannedShot {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, in the cloud's frame (B for a scan)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit, out of the skin
  ShotToolPose pose;
  std::optional<Joints> joints;  ///< empty when unreachable
  std::string unreachable;       ///< why, when unreachable
  double beamTilt = 0;           ///< rad, the beam's angle off the normal (0 unless that was unreachable)
  /// rad, the tool's turn about its beam from the paper's pose (0 unless the TOF sensors needed it to see
  /// the skin inside the operation zone: rollShotsIntoOperationZone, shot_zones.hpp)
  double beamRoll = 0;
  int row = 0;
  /// The zone the tool's TOF sensors would read at this pose over the planned cloud (annotateShotZones,
  /// shot_zones.hpp); empty until predicted. Anything but Operation means the laser would be inhibited.
  std::optional<SafetyZone> tofZone;
};

struct RegionPlan {
  FaceRegion region = FaceRegion::None;
  std::string name;
  std::optional<Error> error;      ///< the region could not be planned
  std::vector<PlannedShot> shots;  ///< in S order
  std::size_t unreachable = 0;
  std::size_t tilted = 0;                ///< shots reachable only with the beam tilted off the normal
  std::size_t droppedAtSeams = 0;        ///< shots removed because a neighbouring region's shot was nearer than a spot
  std::size_t outsideOperationZone = 0;  ///< reachable shots whose predicted TOF zone is not Operation
  std::size_t rolled = 0;                ///< shots turned about the beam from the paper's pose (beamRoll != 0)
  CoverageResult coverage;               ///< of this region's points by the plan's shots
  double pathLength = 0;                 ///< m, along the shots in order
  double maxToolSpeed = 0;               ///< m/s, spot * repetition rate
  double treatmentTime = 0;              ///< s, shots / repetition rate
};

struct ShotPlan {
  std::vector<RegionPlan> regions;
  CoverageResult coverage;  ///< of all planned regions' points by all shots
};

/// `labels` (one per point, FaceRegion values) select the regions; `regions` lists the ones to plan.
Expected<ShotPlan> planShots(std::span<const SurfacePoint> points, std::span<const FaceRegion> labels,
                             std::span<const FaceRegion> regions, const ShotPlanParams& params);

/// Total shots of the plan, reachable ones only if `reachableOnly`.
std::size_t shotCount(const ShotPlan& plan, bool reachableOnly);
/// The plan's shot `index`, counted over all regions in plan order (null past the end).
const PlannedShot* shotAt(const ShotPlan& plan, std::size_t index);
/// The index (over all shots, in plan order) of the n-th reachable shot, n counted from 1 (the robot
/// visits only those); none for n = 0 or past the last.
std::optional<std::size_t> indexOfReachable(const ShotPlan& plan, std::size_t n);

}  // namespace skinlaser
