#include "head_mesher.hpp"

#include <algorithm>
#include <cmath>

namespace skinlaser::assets {

namespace {
/// Outermost crossing of the surface along center + t * dir, t in (0, tMax].
double outermostCrossing(const HeadShape& shape, const Eigen::Vector3d& c, const Eigen::Vector3d& dir, double tMax) {
  const double step = 0.003;
  double tOut = tMax;
  double t = tMax;
  while (t > 0 && shape.value(c + t * dir) > 0) {
    tOut = t;
    t -= step;
  }
  double lo = std::max(t, 0.0), hi = tOut;  // value(lo) <= 0 < value(hi)
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (shape.value(c + mid * dir) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

double RadialGrid::longitude(int c) const {
  return -M_PI + 2.0 * M_PI * c / columns;
}
double RadialGrid::latitude(int r) const {
  return M_PI / 2 - M_PI * (r + 1) / (rows + 1);
}

Eigen::Vector3d directionOf(double lon, double lat) {
  return {std::sin(lon) * std::cos(lat), std::sin(lat), std::cos(lon) * std::cos(lat)};
}

double RadialGrid::radiusAt(double lon, double lat) const {
  const double fc = std::clamp((lon + M_PI) / (2.0 * M_PI) * columns, 0.0, double(columns));
  const double fr = (M_PI / 2 - lat) / M_PI * (rows + 1) - 1.0;
  const int c0 = std::min(int(fc), columns - 1);
  const double tc = fc - c0;
  auto rowValue = [&](int r) {
    if (r < 0) return topRadius;
    if (r >= rows) return bottomRadius;
    return at(c0, r) * (1 - tc) + at(c0 + 1, r) * tc;
  };
  const int r0 = int(std::floor(fr));
  const double tr = fr - r0;
  return rowValue(r0) * (1 - tr) + rowValue(r0 + 1) * tr;
}

RadialGrid sampleRadialGrid(const HeadShape& shape, int columns, int rows) {
  RadialGrid g;
  g.columns = columns;
  g.rows = rows;
  g.center = shape.center();
  g.radius.assign(std::size_t(columns + 1) * rows, 0.0);
  const double tMax = 0.30;
#pragma omp parallel for schedule(dynamic, 4)
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      g.radius[std::size_t(r) * (columns + 1) + c] =
          outermostCrossing(shape, g.center, directionOf(g.longitude(c), g.latitude(r)), tMax);
    }
    g.radius[std::size_t(r) * (columns + 1) + columns] = g.radius[std::size_t(r) * (columns + 1)];
  }
  g.topRadius = outermostCrossing(shape, g.center, {0, 1, 0}, tMax);
  g.bottomRadius = outermostCrossing(shape, g.center, {0, -1, 0}, tMax);
  return g;
}

TriangleMesh meshFromGrid(const RadialGrid& g) {
  TriangleMesh mesh;
  const int stride = g.columns + 1;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c <= g.columns; ++c) {
      const Eigen::Vector3d p = g.center + g.at(c, r) * directionOf(g.longitude(c), g.latitude(r));
      mesh.vertices.push_back(p.cast<float>());
      mesh.uvs.emplace_back(float(c) / g.columns, float(r + 1) / (g.rows + 1));
    }
  }
  const auto top = std::uint32_t(mesh.vertices.size());
  mesh.vertices.push_back((g.center + Eigen::Vector3d(0, g.topRadius, 0)).cast<float>());
  mesh.uvs.emplace_back(0.5f, 0.0f);
  const auto bottom = std::uint32_t(mesh.vertices.size());
  mesh.vertices.push_back((g.center - Eigen::Vector3d(0, g.bottomRadius, 0)).cast<float>());
  mesh.uvs.emplace_back(0.5f, 1.0f);

  auto idx = [&](int c, int r) { return std::uint32_t(r * stride + c); };
  // Counter-clockwise seen from outside: longitude grows towards +x (right when facing the front).
  for (int r = 0; r + 1 < g.rows; ++r) {
    for (int c = 0; c < g.columns; ++c) {
      mesh.triangles.push_back({idx(c, r), idx(c, r + 1), idx(c + 1, r + 1)});
      mesh.triangles.push_back({idx(c, r), idx(c + 1, r + 1), idx(c + 1, r)});
    }
  }
  for (int c = 0; c < g.columns; ++c) {
    mesh.triangles.push_back({top, idx(c, 0), idx(c + 1, 0)});
    mesh.triangles.push_back({bottom, idx(c + 1, g.rows - 1), idx(c, g.rows - 1)});
  }
  computeVertexNormals(mesh);
  return mesh;
}

std::array<Eigen::Vector3d, 68> surfaceLandmarks(const HeadShape& shape) {
  std::array<Eigen::Vector3d, 68> out;
  for (int i = 0; i < 68; ++i) {
    Eigen::Vector2d q = shape.layout().canonical[i];
    if (i <= 16) q.x() *= 0.97;  // jaw contour points are silhouette points: step just inside
    const Eigen::Vector3d start(q.x(), q.y(), 0.2);
    const Eigen::Vector3d dir(0, 0, -1);
    double t = 0, hit = -1;
    for (; t < 0.35; t += 0.0005) {
      if (shape.value(start + t * dir) <= 0) {
        double lo = t - 0.0005, hi = t;
        for (int k = 0; k < 30; ++k) {
          const double mid = 0.5 * (lo + hi);
          (shape.value(start + mid * dir) > 0 ? lo : hi) = mid;
        }
        hit = 0.5 * (lo + hi);
        break;
      }
    }
    out[i] = hit >= 0 ? Eigen::Vector3d(start + hit * dir) : Eigen::Vector3d(q.x(), q.y(), 0.0);
  }
  return out;
}

}  // namespace skinlaser::assets
