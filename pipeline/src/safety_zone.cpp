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

std::optional<SafetyZone> parseSafetyZone(std::string_view name) {
  for (const SafetyZone zone : {SafetyZone::Free, SafetyZone::Near, SafetyZone::Operation, SafetyZone::Danger}) {
    if (name == toString(zone)) return zone;
  }
  return std::nullopt;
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
  std::array<double, 3> first;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    rays[i].origin = T_B_E * sensors[i].position;
    rays[i].direction = (T_B_E.linear() * sensors[i].direction).normalized();
    first[i] = std::numeric_limits<double>::infinity();
  }
  // One pass over the points for the three rays: the first point within the beam radius along each.
  const double r2 = params.beamRadius * params.beamRadius;
  for (const SurfacePoint& p : cloud) {
    if (!p.x.allFinite()) continue;
    const Eigen::Vector3d x = p.x.cast<double>();
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Eigen::Vector3d v = x - rays[i].origin;
      const double along = v.dot(rays[i].direction);
      if (along <= 0.0 || along >= first[i]) continue;
      if (v.squaredNorm() - along * along <= r2) first[i] = along;
    }
  }
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (first[i] > sensors[i].rangeMax) {
      rays[i].reading = std::numeric_limits<double>::infinity();
    } else if (first[i] < sensors[i].rangeMin) {
      rays[i].reading = std::numeric_limits<double>::quiet_NaN();
    } else {
      rays[i].reading = first[i];
    }
  }
  return rays;
}

}  // namespace skinlaser
