#include "pipeline/shot_zones.hpp"

#include <vector>

namespace skinlaser {

void annotateShotZones(ShotPlan& plan, std::span<const SurfacePoint> cloud, const std::array<TofSensorConfig, 3>& tof,
                       const SafetyConfig& safety, const TofRayParams& params) {
  std::vector<PlannedShot*> shots;
  for (RegionPlan& r : plan.regions) {
    r.outsideOperationZone = 0;
    for (PlannedShot& s : r.shots) {
      s.tofZone.reset();
      if (s.joints) shots.push_back(&s);
    }
  }
  if (shots.empty()) return;  // nothing to cast: the cloud need not be indexed
  const TofRayCaster caster(cloud, params);
  const auto n = static_cast<std::ptrdiff_t>(shots.size());
#pragma omp parallel for schedule(dynamic, 8)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    PlannedShot& s = *shots[std::size_t(i)];
    const std::array<TofRay, 3> rays = caster.cast(s.pose.T_B_E, tof);
    const std::array<double, 3> readings = {rays[0].reading, rays[1].reading, rays[2].reading};
    s.tofZone = classifyZone(readings, safety);
  }
  for (RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) {
      if (s.tofZone && *s.tofZone != SafetyZone::Operation) ++r.outsideOperationZone;
    }
  }
}

std::size_t shotsOutsideOperationZone(const ShotPlan& plan) {
  std::size_t n = 0;
  for (const RegionPlan& r : plan.regions) n += r.outsideOperationZone;
  return n;
}

}  // namespace skinlaser
