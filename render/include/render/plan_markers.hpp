#pragma once
// Geometry of what a plan looks like in the 3D view, as triangle meshes for MeshDrawable (pure, no GL):
// each shot a disk of the spot's diameter lying on the skin (oriented by its normal), the path between
// consecutive shots a narrow ribbon on the skin, and the laser handpiece as a slim cone whose tip is the
// focal point and whose axis is the beam.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/safety_zone.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser::render {

struct ShotMarker {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< on the skin
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();   ///< unit, out of the skin
  Rgb colour = {255, 255, 255};
};

struct PlanMarkerStyle {
  float lift = 0.0003f;         ///< m, markers float this far above the skin (no fighting with its points)
  int diskSegments = 16;        ///< triangles per disk
  float ribbonWidth = 0.0005f;  ///< m
  Rgb ribbonColour = {255, 255, 255};
};

/// One disk per shot, `diameter` across (the spot), in the plane normal to the shot's normal.
void appendShotDisks(TriangleMesh& mesh, std::span<const ShotMarker> shots, float diameter,
                     const PlanMarkerStyle& style = {});

/// A ribbon from each shot to the next (the order the tool visits them), lying in the skin's tangent plane.
void appendPathRibbon(TriangleMesh& mesh, std::span<const ShotMarker> shots, const PlanMarkerStyle& style = {});

/// The handpiece: a cone from the focal point `tip` back along `axis` (unit, from the tip towards the
/// tool) for `length`, `radius` at its base.
void appendToolCone(TriangleMesh& mesh, const Eigen::Vector3f& tip, const Eigen::Vector3f& axis, float length,
                    float radius, Rgb colour, int segments = 24);

/// The colour each safety zone is drawn in (free green, near amber, operation blue, danger red).
Rgb zoneColour(SafetyZone zone);

/// Each TOF sensor's ray as a thin prism (`radius`, `sides` faces) from the sensor to where it meets the
/// skin, coloured by the zone its own reading gives; a ray that meets nothing in range is drawn `freeLength`
/// long, one that meets the skin nearer than the sensor can measure as a short danger-red stub.
void appendTofRays(TriangleMesh& mesh, std::span<const TofRay> rays, const SafetyConfig& safety,
                   float freeLength = 0.3f, float radius = 0.001f, int sides = 6);

/// Bounds of the plan's shots grown by `margin` (m) on every side (empty without shots): a view fitted to
/// it shows the treated skin.
Eigen::AlignedBox3f planBounds(const ShotPlan& plan, float margin);

/// m: the snapshots draw a cloud's points about three spacings wide, camera-facing; markers this far out
/// along the normal clear them where the skin turns away from the view (the cheeks seen from the front).
inline constexpr float kSnapshotMarkerLift = 0.003f;

inline constexpr Rgb kPlannedShot = {120, 230, 255}, kVisitedShot = {255, 150, 40}, kUnreachableShot = {255, 40, 40},
                     kToolColour = {235, 235, 245};

/// The preview's geometry in the plan's frame: every shot a disk (planned, visited by the dry run, or
/// unreachable in its own colour), the path through each region's shots, and the handpiece at shot
/// `toolAt` (counted over all regions in plan order) when it is set. Pure.
/// `lift` (m) floats the disks and paths above the skin: enough to clear the cloud's point sprites.
TriangleMesh planPreviewMesh(const ShotPlan& plan, double spotDiameter, std::size_t visited,
                             std::optional<std::size_t> toolAt, float lift = PlanMarkerStyle{}.lift);

}  // namespace skinlaser::render
