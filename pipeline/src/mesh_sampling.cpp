#include <algorithm>
#include <cmath>
#include <random>

#include "pipeline/mesh.hpp"

namespace skinlaser {

Expected<Cloud> sampleMesh(const TriangleMesh& mesh, const MeshSamplingParams& params) {
  if (!(params.density > 0) || !std::isfinite(params.density))
    return makeError(ErrorCode::InvalidArgument, "mesh sampling density must be a positive number");
  if (mesh.triangles.empty()) return makeError(ErrorCode::Degenerate, "mesh has no triangles to sample");

  // Cumulative triangle areas for area-weighted selection.
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[i] = total;
  }
  if (!(total > 0)) return makeError(ErrorCode::Degenerate, "mesh has zero surface area");
  const double expected = total * params.density;
  if (expected > 5.0e7)
    return makeError(ErrorCode::InvalidArgument, "mesh sampling would produce over 50 million points");
  const auto count = static_cast<std::size_t>(std::llround(expected));

  std::mt19937_64 rng(params.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Cloud cloud;
  cloud.points.resize(count);
  cloud.width = static_cast<std::uint32_t>(count);
  cloud.height = 1;
  cloud.hasNormals = true;
  cloud.hasColors = true;
  const bool smooth = mesh.hasNormals();
  const bool textured = mesh.hasTexture() && mesh.hasUvs();
  const bool colored = mesh.hasColors();
  for (std::size_t k = 0; k < count; ++k) {
    const double r = uni(rng) * total;
    const std::size_t ti = std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin(), mesh.triangles.size() - 1);
    const auto& t = mesh.triangles[ti];
    double s1 = std::sqrt(uni(rng)), s2 = uni(rng);
    const float w0 = static_cast<float>(1.0 - s1), w1 = static_cast<float>(s1 * (1.0 - s2)),
                w2 = static_cast<float>(s1 * s2);
    SurfacePoint& p = cloud.points[k];
    p.x = w0 * mesh.vertices[t[0]] + w1 * mesh.vertices[t[1]] + w2 * mesh.vertices[t[2]];
    Eigen::Vector3f n =
        smooth ? Eigen::Vector3f(w0 * mesh.normals[t[0]] + w1 * mesh.normals[t[1]] + w2 * mesh.normals[t[2]])
               : Eigen::Vector3f(
                     (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]));
    const float len = n.norm();
    p.n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
    if (textured) {
      p.c = sampleTexture(mesh.texture, w0 * mesh.uvs[t[0]] + w1 * mesh.uvs[t[1]] + w2 * mesh.uvs[t[2]]);
    } else if (colored) {
      for (int ch = 0; ch < 3; ++ch) {
        p.c[ch] = static_cast<std::uint8_t>(std::clamp(
            w0 * mesh.colors[t[0]][ch] + w1 * mesh.colors[t[1]][ch] + w2 * mesh.colors[t[2]][ch] + 0.5f, 0.0f, 255.0f));
      }
    } else {
      p.c = {200, 180, 165};
    }
  }
  return cloud;
}

}  // namespace skinlaser
