#pragma once
// The safety zone of the tool from its three TOF distance readings (docs/config.md, "Zone distances are
// TOF readings"): the smallest reading decides, and a reading that is not a known distance counts as
// danger, never as free space (SAFETY.md R13). And the readings the sensors would give at a planned tool
// pose over a face cloud (their rays cast on the points), for the plan preview and the plan's zones.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pipeline/cell_config.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

enum class SafetyZone {
  Free,       ///< beyond free_distance_m: normal speed
  Near,       ///< between the bands: laser inhibited, tool speed capped at max_tool_speed_near_face
  Operation,  ///< [operation_min_m, operation_max_m]: the only band where the laser may fire
  Danger,     ///< closer than danger_distance_m, or a reading that is not a known distance
};
const char* toString(SafetyZone zone);
/// The zone spelt as toString spells it; none for anything else.
std::optional<SafetyZone> parseSafetyZone(std::string_view name);

/// A TOF reading for the zone: metres; +infinity when the sensor saw nothing within its range (a known
/// reading: free space); NaN for anything else (no data, stale, garbage), which counts as danger.
SafetyZone classifyZone(std::span<const double> readings, const SafetyConfig& safety);

struct TofRay {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();      ///< the sensor, in the cloud's frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit
  /// What the sensor would read: the distance to the first point of the cloud along the ray; +infinity
  /// when no point lies within the sensor's range, NaN when the first lies nearer than its shortest
  /// distance (the sensor cannot measure it).
  double reading = 0;
};

struct TofRayParams {
  double beamRadius = 0.002;  ///< m, a point within this distance of the ray is on the sensor's spot
};

/// The three sensors' rays at the flange pose T_B_E (the cloud in B), each cast on the cloud's finite points
/// (every point tested: for a single pose).
std::array<TofRay, 3> castTofRays(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors,
                                  std::span<const SurfacePoint> cloud, const TofRayParams& params = {});

/// The same rays, and the same readings, for many poses over one cloud: the cloud's finite points are indexed
/// once, and each ray is marched through the cloud's bounding box, asking the index for the points near
/// each of its steps, until no nearer point can turn up. cast() may be called from several threads.
class TofRayCaster {
 public:
  explicit TofRayCaster(std::span<const SurfacePoint> cloud, const TofRayParams& params = {});
  std::array<TofRay, 3> cast(const Pose& T_B_E, const std::array<TofSensorConfig, 3>& sensors) const;

 private:
  /// The distance along the ray to its first point within the beam radius, looking no farther than
  /// `reach` (infinity when there is none).
  double firstAlong(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double reach) const;

  TofRayParams m_params;
  std::vector<Eigen::Vector3d> m_points;
  PointIndex m_index;
  Eigen::Vector3d m_lo, m_hi;  ///< the points' bounding box, grown by the beam radius
};

}  // namespace skinlaser
