#include "render/plan_markers.hpp"

#include <cmath>
#include <vector>

#include "render/region_colours.hpp"

namespace skinlaser::render {

namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

/// Two unit vectors that make a right-handed frame with n.
void tangents(const Eigen::Vector3f& n, Eigen::Vector3f& u, Eigen::Vector3f& v) {
  const Eigen::Vector3f helper = std::abs(n.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  u = n.cross(helper).normalized();
  v = n.cross(u);
}

std::uint32_t addVertex(TriangleMesh& mesh, const Eigen::Vector3f& x, const Eigen::Vector3f& n, Rgb colour) {
  mesh.vertices.push_back(x);
  mesh.normals.push_back(n);
  mesh.colors.push_back(colour);
  return static_cast<std::uint32_t>(mesh.vertices.size() - 1);
}

Eigen::Vector3f unitOr(const Eigen::Vector3f& n, const Eigen::Vector3f& fallback) {
  const float length = n.norm();
  return length > 1e-6f && std::isfinite(length) ? Eigen::Vector3f(n / length) : fallback;
}

}  // namespace

void appendShotDisks(TriangleMesh& mesh, std::span<const ShotMarker> shots, float diameter,
                     const PlanMarkerStyle& style) {
  const int segments = std::max(3, style.diskSegments);
  for (const ShotMarker& shot : shots) {
    if (!shot.position.allFinite()) continue;
    const Eigen::Vector3f n = unitOr(shot.normal, Eigen::Vector3f::UnitZ());
    Eigen::Vector3f u, v;
    tangents(n, u, v);
    const Eigen::Vector3f centre = shot.position + style.lift * n;
    const std::uint32_t c = addVertex(mesh, centre, n, shot.colour);
    for (int k = 0; k < segments; ++k) {
      const float a = kTwoPi * static_cast<float>(k) / static_cast<float>(segments);
      addVertex(mesh, centre + 0.5f * diameter * (std::cos(a) * u + std::sin(a) * v), n, shot.colour);
    }
    for (int k = 0; k < segments; ++k) {
      mesh.triangles.push_back(
          {c, c + 1 + static_cast<std::uint32_t>(k), c + 1 + static_cast<std::uint32_t>((k + 1) % segments)});
    }
  }
}

void appendPathRibbon(TriangleMesh& mesh, std::span<const ShotMarker> shots, const PlanMarkerStyle& style) {
  for (std::size_t i = 1; i < shots.size(); ++i) {
    const ShotMarker &a = shots[i - 1], &b = shots[i];
    if (!a.position.allFinite() || !b.position.allFinite()) continue;
    const Eigen::Vector3f d = b.position - a.position;
    if (d.norm() < 1e-6f) continue;
    const Eigen::Vector3f na = unitOr(a.normal, Eigen::Vector3f::UnitZ());
    const Eigen::Vector3f nb = unitOr(b.normal, na);
    const Eigen::Vector3f n = unitOr(na + nb, na);
    const Eigen::Vector3f side = unitOr(n.cross(d), Eigen::Vector3f::UnitX()) * (0.5f * style.ribbonWidth);
    // Above the disks, so that the path reads on top of them.
    const Eigen::Vector3f pa = a.position + 2.0f * style.lift * na, pb = b.position + 2.0f * style.lift * nb;
    const std::uint32_t k0 = addVertex(mesh, pa - side, n, style.ribbonColour);
    addVertex(mesh, pa + side, n, style.ribbonColour);
    addVertex(mesh, pb + side, n, style.ribbonColour);
    addVertex(mesh, pb - side, n, style.ribbonColour);
    mesh.triangles.push_back({k0, k0 + 1, k0 + 2});
    mesh.triangles.push_back({k0, k0 + 2, k0 + 3});
  }
}

void appendToolCone(TriangleMesh& mesh, const Eigen::Vector3f& tip, const Eigen::Vector3f& axis, float length,
                    float radius, Rgb colour, int segments) {
  if (!tip.allFinite()) return;
  segments = std::max(3, segments);
  const Eigen::Vector3f a = unitOr(axis, Eigen::Vector3f::UnitZ());
  Eigen::Vector3f u, v;
  tangents(a, u, v);
  const Eigen::Vector3f base = tip + length * a;
  const std::uint32_t apex = addVertex(mesh, tip, -a, colour);
  const std::uint32_t centre = addVertex(mesh, base, a, colour);
  const std::uint32_t first = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int k = 0; k < segments; ++k) {
    const float t = kTwoPi * static_cast<float>(k) / static_cast<float>(segments);
    const Eigen::Vector3f radial = std::cos(t) * u + std::sin(t) * v;
    // The side's normal: radial, tilted back towards the tip by the cone's half-angle.
    const Eigen::Vector3f n = (length * radial - radius * a).normalized();
    addVertex(mesh, base + radius * radial, n, colour);
  }
  for (int k = 0; k < segments; ++k) {
    const std::uint32_t p = first + static_cast<std::uint32_t>(k);
    const std::uint32_t q = first + static_cast<std::uint32_t>((k + 1) % segments);
    mesh.triangles.push_back({apex, q, p});
    mesh.triangles.push_back({centre, p, q});
  }
}

Rgb zoneColour(SafetyZone zone) {
  switch (zone) {
    case SafetyZone::Free:
      return {80, 200, 120};
    case SafetyZone::Near:
      return {240, 190, 60};
    case SafetyZone::Operation:
      return {70, 150, 255};
    case SafetyZone::Danger:
      return {240, 50, 50};
  }
  return {240, 50, 50};
}

void appendTofRays(TriangleMesh& mesh, std::span<const TofRay> rays, const SafetyConfig& safety, float freeLength,
                   float radius, int sides) {
  sides = std::max(3, sides);
  for (const TofRay& ray : rays) {
    const Eigen::Vector3f from = ray.origin.cast<float>();
    const Eigen::Vector3f a = unitOr(ray.direction.cast<float>(), Eigen::Vector3f::UnitZ());
    if (!from.allFinite()) continue;
    const double reading = ray.reading;
    float length = freeLength;
    if (std::isnan(reading)) {
      length = 0.02f;
    } else if (std::isfinite(reading)) {
      length = static_cast<float>(reading);
    }
    const Rgb colour = zoneColour(classifyZone(std::span<const double>(&reading, 1), safety));
    Eigen::Vector3f u, v;
    tangents(a, u, v);
    const std::uint32_t first = static_cast<std::uint32_t>(mesh.vertices.size());
    for (int k = 0; k < sides; ++k) {
      const float t = kTwoPi * static_cast<float>(k) / static_cast<float>(sides);
      const Eigen::Vector3f radial = std::cos(t) * u + std::sin(t) * v;
      addVertex(mesh, from + radius * radial, radial, colour);
      addVertex(mesh, from + length * a + radius * radial, radial, colour);
    }
    for (int k = 0; k < sides; ++k) {
      const std::uint32_t p = first + 2 * static_cast<std::uint32_t>(k);
      const std::uint32_t q = first + 2 * static_cast<std::uint32_t>((k + 1) % sides);
      mesh.triangles.push_back({p, q, q + 1});
      mesh.triangles.push_back({p, q + 1, p + 1});
    }
  }
}

TriangleMesh planPreviewMesh(const ShotPlan& plan, double spotDiameter, std::size_t visited,
                             std::optional<std::size_t> toolAt, float lift) {
  TriangleMesh mesh;
  std::size_t reachableIndex = 0;  // the dry run counts reachable shots only
  std::size_t index = 0;
  for (const RegionPlan& r : plan.regions) {
    std::vector<ShotMarker> markers;
    markers.reserve(r.shots.size());
    for (const PlannedShot& s : r.shots) {
      ShotMarker m;
      m.position = s.position.cast<float>();
      m.normal = s.normal.cast<float>();
      if (!s.joints) {
        m.colour = kUnreachableShot;
      } else {
        m.colour = reachableIndex < visited ? kVisitedShot : kPlannedShot;
        ++reachableIndex;
      }
      if (toolAt && *toolAt == index) {
        // The beam runs along -normal into the skin: the handpiece stands on the normal's side.
        appendToolCone(mesh, m.position, m.normal, 0.06f, 0.008f, kToolColour);
      }
      ++index;
      markers.push_back(m);
    }
    PlanMarkerStyle style;
    style.lift = lift;
    style.ribbonColour = regionColour(r.region);
    appendShotDisks(mesh, markers, static_cast<float>(spotDiameter), style);
    appendPathRibbon(mesh, markers, style);
  }
  return mesh;
}

Eigen::AlignedBox3f planBounds(const ShotPlan& plan, float margin) {
  Eigen::AlignedBox3f box;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) {
      if (s.position.allFinite()) box.extend(s.position.cast<float>());
    }
  }
  if (!box.isEmpty()) {
    box.min().array() -= margin;
    box.max().array() += margin;
  }
  return box;
}

}  // namespace skinlaser::render
