#include "pipeline/safety_zone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinlaser {

const char* toString(SafetyZone zone) {
  switch (zone) {
    case SafetyZone::Free:
      return "free";
    case SafetyZone::Near:
      return "near";
    case SafetyZone::Operation:
      return "operation";
    case SafetyZone::Danger:
      return "danger";
  }
  return "danger";
}

SafetyZone classifyZone(std::span<const double> readings, const SafetyConfig& safety) {
  if (readings.empty()) return SafetyZone::Danger;
  double nearest = std::numeric_limits<double>::infinity();
  for (double d : readings) {
    if (std::isnan(d) || d < 0.0) return SafetyZone::Danger;
    nearest = std::min(nearest, d);
  }
  if (nearest < safety.dangerDistance) return SafetyZone::Danger;
  if (nearest >= safety.operationMin && nearest <= safety.operationMax) return SafetyZone::Operation;
  if (nearest > safety.freeDistance) return SafetyZone::Free;
  return SafetyZone::Near;
}

std::array<TofRay, 3> castTofRays(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors,
                                  std::span<const SurfacePoint> cloud, const TofRayParams& params) {
  std::array<TofRay, 3> rays;
  const double r2 = params.beamRadius * params.beamRadius;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    TofRay& ray = rays[i];
    ray.origin = T_B_E * sensors[i].position;
    ray.direction = (T_B_E.linear() * sensors[i].direction).normalized();
    double first = std::numeric_limits<double>::infinity();
    for (const SurfacePoint& p : cloud) {
      if (!p.x.allFinite()) continue;
      const Eigen::Vector3d v = p.x.cast<double>() - ray.origin;
      const double along = v.dot(ray.direction);
      if (along <= 0.0 || along >= first) continue;
      if (v.squaredNorm() - along * along <= r2) first = along;
    }
    if (first > sensors[i].rangeMax) {
      ray.reading = std::numeric_limits<double>::infinity();
    } else if (first < sensors[i].rangeMin) {
      ray.reading = std::numeric_limits<double>::quiet_NaN();
    } else {
      ray.reading = first;
    }
  }
  return rays;
}

}  // namespace skinlaser
