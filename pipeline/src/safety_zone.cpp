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

namespace {

/// The rays of the sensors at T_B_E, their first points still to be found.
std::array<TofRay, 3> raysAt(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors) {
  std::array<TofRay, 3> rays;
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    rays[i].origin = T_B_E * sensors[i].position;
    rays[i].direction = (T_B_E.linear() * sensors[i].direction).normalized();
  }
  return rays;
}

/// Lowers `first` to the distance along the ray of x when x lies on the beam, ahead of the sensor and
/// nearer than `first`.
void onBeam(const TofRay& ray, const Eigen::Vector3d& x, double r2, double& first) {
  const Eigen::Vector3d v = x - ray.origin;
  const double along = v.dot(ray.direction);
  if (along <= 0.0 || along >= first) return;
  if (v.squaredNorm() - along * along <= r2) first = along;
}

/// The reading of a sensor whose first point along its ray lies at `first`.
double reading(double first, const TofSensorConfig& sensor) {
  if (first > sensor.rangeMax) return std::numeric_limits<double>::infinity();
  if (first < sensor.rangeMin) return std::numeric_limits<double>::quiet_NaN();
  return first;
}

}  // namespace

std::array<TofRay, 3> castTofRays(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors,
                                  std::span<const SurfacePoint> cloud, const TofRayParams& params) {
  std::array<TofRay, 3> rays = raysAt(T_B_E, sensors);
  std::array<double, 3> first;
  first.fill(std::numeric_limits<double>::infinity());
  // One pass over the points for the three rays: the first point within the beam radius along each.
  const double r2 = params.beamRadius * params.beamRadius;
  for (const SurfacePoint& p : cloud) {
    if (!p.x.allFinite()) continue;
    const Eigen::Vector3d x = p.x.cast<double>();
    for (std::size_t i = 0; i < rays.size(); ++i) onBeam(rays[i], x, r2, first[i]);
  }
  for (std::size_t i = 0; i < rays.size(); ++i) rays[i].reading = reading(first[i], sensors[i]);
  return rays;
}

namespace {

std::vector<Eigen::Vector3d> finitePoints(std::span<const SurfacePoint> cloud) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(cloud.size());
  for (const SurfacePoint& p : cloud) {
    if (p.x.allFinite()) out.push_back(p.x.cast<double>());
  }
  return out;
}

}  // namespace

TofRayCaster::TofRayCaster(std::span<const SurfacePoint> cloud, const TofRayParams& params)
    : m_params(params), m_points(finitePoints(cloud)), m_index(m_points) {
  m_params.beamRadius = std::abs(params.beamRadius);  // castTofRays uses its square
  m_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  m_hi = -m_lo;
  for (const Eigen::Vector3d& x : m_points) {
    m_lo = m_lo.cwiseMin(x);
    m_hi = m_hi.cwiseMax(x);
  }
  m_lo.array() -= m_params.beamRadius;
  m_hi.array() += m_params.beamRadius;
}

double TofRayCaster::firstAlong(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double reach) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (m_points.empty()) return kInf;
  // The stretch [t0, t1] of the ray inside the bounding box: every point on the beam lies there.
  double t0 = 0.0, t1 = reach;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(direction[k]) < 1e-12) {
      if (origin[k] < m_lo[k] || origin[k] > m_hi[k]) return kInf;
      continue;
    }
    double a = (m_lo[k] - origin[k]) / direction[k], b = (m_hi[k] - origin[k]) / direction[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return kInf;
  // Steps of two beam radii: a point on the beam at distance `along` lies within sqrt(r^2 + (step/2)^2) of
  // the step nearest to it. Once a point is found, steps beyond it by more than half a step cannot find a
  // nearer one.
  const double r = m_params.beamRadius, r2 = r * r;
  const double step = 2.0 * std::max(r, 1e-4);
  const double search = std::sqrt(r2 + 0.25 * step * step) * (1 + 1e-9);
  const TofRay ray{origin, direction, 0.0};
  double first = kInf;
  for (double a = t0; a <= t1 + 0.5 * step && a - 0.5 * step < first; a += step) {
    for (const Neighbor& nb : m_index.withinRadius(origin + a * direction, search)) {
      onBeam(ray, m_points[nb.index], r2, first);
    }
  }
  return first;
}

std::array<TofRay, 3> TofRayCaster::cast(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors) const {
  std::array<TofRay, 3> rays = raysAt(T_B_E, sensors);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    // A point past the sensor's range reads as nothing; a little beyond it is looked at so that the reading
    // is the one castTofRays gives.
    const double first = firstAlong(rays[i].origin, rays[i].direction, sensors[i].rangeMax);
    rays[i].reading = reading(first, sensors[i]);
  }
  return rays;
}

}  // namespace skinlaser
