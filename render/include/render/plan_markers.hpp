#pragma once
// Geometry of what a plan looks like in the 3D view, as triangle meshes for MeshDrawable (pure, no GL):
// each shot a disk of the spot's diameter lying on the skin (oriented by its normal), the path between
// consecutive shots a narrow ribbon on the skin, and the laser handpiece as a slim cone whose tip is the
// focal point and whose axis is the beam.
#include <Eigen/Core>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/mesh.hpp"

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

}  // namespace skinlaser::render
