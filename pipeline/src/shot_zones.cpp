#include "pipeline/shot_zones.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

namespace skinlaser {

namespace {

SafetyZone zoneAt(const TofRayCaster& caster, const Pose& T_B_E, const std::array<TofSensorConfig, 3>& tof,
                  const SafetyConfig& safety) {
  const std::array<TofRay, 3> rays = caster.cast(T_B_E, tof);
  const std::array<double, 3> readings = {rays[0].reading, rays[1].reading, rays[2].reading};
  return classifyZone(readings, safety);
}

/// Clears the zones; returns whether any shot is reachable (else nothing needs casting, nor the cloud indexing).
bool clearZones(ShotPlan& plan) {
  bool any = false;
  for (RegionPlan& r : plan.regions) {
    r.outsideOperationZone = 0;
    for (PlannedShot& s : r.shots) {
      s.tofZone.reset();
      any = any || s.joints.has_value();
    }
  }
  return any;
}

void countZones(ShotPlan& plan) {
  for (RegionPlan& r : plan.regions) {
    r.outsideOperationZone = 0;
    r.rolled = 0;
    for (const PlannedShot& s : r.shots) {
      if (s.tofZone && *s.tofZone != SafetyZone::Operation) ++r.outsideOperationZone;
      if (s.beamRoll != 0) ++r.rolled;
    }
  }
}

/// The rolls to try after `previous`: itself, then alternately one step more and one less, out to half a
/// turn each way, each wrapped to (-pi, pi].
std::vector<double> rollsAround(double previous, double step) {
  std::vector<double> rolls{previous};
  const int n = std::max(1, static_cast<int>(std::round(std::numbers::pi / step)));
  for (int k = 1; k <= n; ++k) {
    rolls.push_back(wrapToPi(previous + k * step));
    if (k < n || k * step < std::numbers::pi - 1e-9) rolls.push_back(wrapToPi(previous - k * step));
  }
  return rolls;
}

/// One region's shots in order: each turned to the roll nearest the previous shot's at which the sensors read
/// the operation zone and the arm reaches it from the previous shot's joints.
void rollRegion(RegionPlan& region, const TofRayCaster& caster, const std::array<TofSensorConfig, 3>& tof,
                const SafetyConfig& safety, const ShotRollParams& params) {
  double previousRoll = 0;
  std::optional<Joints> previousJoints;
  bool previousMoved = false;  // the previous shot's joints are not those the plan seeded this shot's from
  for (PlannedShot& s : region.shots) {
    if (!s.joints) continue;
    // The pose at roll 0 (the paper's) and the flange in the laser's frame, which the roll turns with it.
    const Pose T_B_L0 = s.pose.T_B_L * Eigen::AngleAxisd(-s.beamRoll, Eigen::Vector3d::UnitZ());
    const Pose T_L_E = s.pose.T_B_L.inverse() * s.pose.T_B_E;
    const Joints seed = previousJoints.value_or(*s.joints);
    bool moved = false, inZone = false;
    std::optional<SafetyZone> ownZone;  // at the pose the shot has, once cast
    for (const double roll : params.step > 0 ? rollsAround(previousRoll, params.step) : std::vector<double>{}) {
      const Pose T_B_L = T_B_L0 * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ());
      const Pose T_B_E = T_B_L * T_L_E;
      const bool samePose = std::abs(wrapToPi(roll - s.beamRoll)) < 1e-9;
      const SafetyZone zone = zoneAt(caster, T_B_E, tof, safety);
      if (samePose) ownZone = zone;
      if (zone != SafetyZone::Operation) continue;
      if (samePose && !previousMoved) {  // the pose it has, reached from the shot before as planned
        inZone = true;
        break;
      }
      auto q = checkReachable(T_B_E, seed);
      if (!q && samePose) {  // its planned joints still reach it (the motion hops if the branch changes)
        inZone = true;
        break;
      }
      if (!q) continue;
      s.pose.T_B_L = T_B_L;
      s.pose.T_B_E = T_B_E;
      s.pose.ur = toUrPose(T_B_E);
      s.beamRoll = samePose ? s.beamRoll : roll;
      s.joints = *q;
      inZone = moved = true;
      break;
    }
    s.tofZone = inZone ? SafetyZone::Operation : ownZone ? *ownZone : zoneAt(caster, s.pose.T_B_E, tof, safety);
    previousRoll = s.beamRoll;
    previousJoints = s.joints;
    previousMoved = moved;
  }
}

}  // namespace

void annotateShotZones(ShotPlan& plan, std::span<const SurfacePoint> cloud, const std::array<TofSensorConfig, 3>& tof,
                       const SafetyConfig& safety, const TofRayParams& params) {
  if (!clearZones(plan)) return;
  std::vector<PlannedShot*> shots;
  for (RegionPlan& r : plan.regions) {
    for (PlannedShot& s : r.shots) {
      if (s.joints) shots.push_back(&s);
    }
  }
  const TofRayCaster caster(cloud, params);
  const auto n = static_cast<std::ptrdiff_t>(shots.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    PlannedShot& s = *shots[std::size_t(i)];
    s.tofZone = zoneAt(caster, s.pose.T_B_E, tof, safety);
  }
  countZones(plan);
}

void rollShotsIntoOperationZone(ShotPlan& plan, std::span<const SurfacePoint> cloud,
                                const std::array<TofSensorConfig, 3>& tof, const SafetyConfig& safety,
                                const ShotRollParams& params) {
  if (!clearZones(plan)) return;
  const TofRayCaster caster(cloud, params.rays);
  const auto n = static_cast<std::ptrdiff_t>(plan.regions.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) rollRegion(plan.regions[std::size_t(i)], caster, tof, safety, params);
  countZones(plan);
}

std::size_t shotsOutsideOperationZone(const ShotPlan& plan) {
  std::size_t n = 0;
  for (const RegionPlan& r : plan.regions) n += r.outsideOperationZone;
  return n;
}

}  // namespace skinlaser
