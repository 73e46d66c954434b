#pragma once
// How well a reconstructed face matches the mesh it was scanned from: the point-to-plane distance of every
// point in the seven face regions (segmented with the frontal view) to the densely sampled mesh, and the
// largest hole (the mesh's face points farthest from the cloud). Shared by the reconstruction tests.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "pipeline/face_regions.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/point_index.hpp"

namespace skinlaser::test {

/// The mesh's depth seen from a camera (metres along its axis per pixel, infinity where nothing is), by
/// rasterising every triangle at `scale` times the camera's resolution. Exact visibility for the ground truth.
struct MeshDepthMap {
  CameraIntrinsics K;  ///< the scaled camera
  std::vector<float> depth;

  MeshDepthMap(const TriangleMesh& mesh, const Pose& T_C_H, const CameraIntrinsics& camera, int scale = 2) : K(camera) {
    K.fx *= scale;
    K.fy *= scale;
    K.cx = (camera.cx + 0.5) * scale - 0.5;
    K.cy = (camera.cy + 0.5) * scale - 0.5;
    K.width = camera.width * scale;
    K.height = camera.height * scale;
    depth.assign(static_cast<std::size_t>(K.width) * static_cast<std::size_t>(K.height),
                 std::numeric_limits<float>::infinity());
    std::vector<Eigen::Vector3d> c(mesh.vertices.size());
    for (std::size_t i = 0; i < c.size(); ++i) c[i] = T_C_H * mesh.vertices[i].cast<double>();
    for (const auto& tri : mesh.triangles) {
      const Eigen::Vector3d& a = c[tri[0]];
      const Eigen::Vector3d& b = c[tri[1]];
      const Eigen::Vector3d& d = c[tri[2]];
      if (a.z() <= 1e-3 || b.z() <= 1e-3 || d.z() <= 1e-3) continue;
      const Eigen::Vector2d pa = K.project(a), pb = K.project(b), pd = K.project(d);
      const double area = (pb - pa).x() * (pd - pa).y() - (pb - pa).y() * (pd - pa).x();
      if (std::abs(area) < 1e-12) continue;
      const int u0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.x(), pb.x(), pd.x()}))));
      const int u1 = std::min(K.width - 1, static_cast<int>(std::floor(std::max({pa.x(), pb.x(), pd.x()}))));
      const int v0 = std::max(0, static_cast<int>(std::ceil(std::min({pa.y(), pb.y(), pd.y()}))));
      const int v1 = std::min(K.height - 1, static_cast<int>(std::floor(std::max({pa.y(), pb.y(), pd.y()}))));
      for (int v = v0; v <= v1; ++v) {
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector2d q(u, v);
          auto edge = [](const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& x) {
            return (p1 - p0).x() * (x - p0).y() - (p1 - p0).y() * (x - p0).x();
          };
          const double wa = edge(pb, pd, q) / area, wb = edge(pd, pa, q) / area, wd = edge(pa, pb, q) / area;
          if (wa < 0 || wb < 0 || wd < 0) continue;
          const double z = 1.0 / (wa / a.z() + wb / b.z() + wd / d.z());  // perspective-correct
          float& cell =
              depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(K.width) + static_cast<std::size_t>(u)];
          cell = std::min(cell, static_cast<float>(z));
        }
      }
    }
  }

  /// x (camera frame) is on the surface seen from the camera: no nearer than `tolerance` behind the
  /// farthest of the seen depths in the 3x3 pixels around it (so skin at a grazing angle counts as seen).
  bool visible(const Eigen::Vector3d& x, double tolerance) const {
    if (x.z() <= 0) return false;
    const Eigen::Vector2d p = K.project(x);
    const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
    double seen = -1;
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        if (u + du < 0 || v + dv < 0 || u + du >= K.width || v + dv >= K.height) continue;
        const float z = depth[static_cast<std::size_t>(v + dv) * static_cast<std::size_t>(K.width) +
                              static_cast<std::size_t>(u + du)];
        if (std::isfinite(z)) seen = std::max(seen, static_cast<double>(z));
      }
    }
    return seen > 0 && x.z() <= seen + tolerance;
  }
};

struct FaceAccuracy {
  std::size_t facePoints = 0;                                 ///< cloud points in the face regions
  double rms = 0, median = 0, p95 = 0, p99 = 0, largest = 0;  ///< m, distances to the mesh
  double hole = 0;                           ///< m, the face's mesh point farthest from the cloud (a hole's radius)
  std::size_t probes = 0;                    ///< mesh face points the hole was judged on
  FaceRegion holeRegion = FaceRegion::None;  ///< where the largest hole is
  Eigen::Vector3d holeAt = Eigen::Vector3d::Zero();  ///< that face point, in B
  bool ok = false;                                   ///< false: the segmentation or the sampling failed
};

inline FaceAccuracy faceAccuracy(const Cloud& cloud, const TriangleMesh& mesh, const Pose& T_B_H,
                                 const Landmarks2d& frontalLandmarks, const FrontalView& frontal) {
  FaceAccuracy a;
  MeshSamplingParams dense;
  dense.density = 2.5e7;  // one sample per 0.2 mm x 0.2 mm
  auto truth = sampleMesh(mesh, dense);
  if (!truth) return a;
  std::vector<Eigen::Vector3d> truthX, truthN;
  std::vector<SurfacePoint> truthInB;
  for (SurfacePoint p : truth->points) {
    p.x = (T_B_H * p.x.cast<double>()).cast<float>();
    p.n = (T_B_H.linear() * p.n.cast<double>()).cast<float>();
    truthX.push_back(p.x.cast<double>());
    truthN.push_back(p.n.cast<double>());
    truthInB.push_back(p);
  }
  auto regions = segmentFace(cloud.points, frontalLandmarks, frontal);
  if (!regions) return a;
  const PointIndex truthIndex(truthX);
  double sum2 = 0;
  std::vector<double> distances;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (regions->labels[i] == FaceRegion::None) continue;
    const Eigen::Vector3d x = cloud.points[i].x.cast<double>();
    const auto nn = truthIndex.nearest(x, 1);
    const double d = (x - truthX[nn[0].index]).dot(truthN[nn[0].index]);
    sum2 += d * d;
    distances.push_back(std::abs(d));
  }
  if (distances.empty()) return a;
  std::sort(distances.begin(), distances.end());
  a.facePoints = distances.size();
  a.rms = std::sqrt(sum2 / double(distances.size()));
  a.median = distances[distances.size() / 2];
  a.p95 = distances[distances.size() * 95 / 100];
  a.p99 = distances[distances.size() * 99 / 100];
  a.largest = distances.back();
  // Holes: every 20th mesh sample in the face regions that the frontal camera sees (exactly, by the
  // mesh's own depth map: inner parts of a mesh, e.g. a mouth or nasal cavity, and skin hidden under the
  // chin are no part of the face the operator treats), and its distance to the cloud. The regions of all
  // samples, so that the segmentation's depth test sees the whole outer surface.
  auto truthRegions = segmentFace(truthInB, frontalLandmarks, frontal);
  if (!truthRegions) return a;
  std::vector<SurfacePoint> probes;
  std::vector<FaceRegion> probeLabels;
  const Pose T_C_B = frontal.T_W_C.inverse();
  const MeshDepthMap seen(mesh, T_C_B * T_B_H, frontal.intrinsics);
  for (std::size_t i = 0; i < truthInB.size(); i += 20) {
    if (!seen.visible(T_C_B * truthInB[i].x.cast<double>(), 0.001)) continue;
    probes.push_back(truthInB[i]);
    probeLabels.push_back(truthRegions->labels[i]);
  }
  std::vector<Eigen::Vector3d> cloudX;
  for (const SurfacePoint& p : cloud.points) cloudX.push_back(p.x.cast<double>());
  const PointIndex cloudIndex(cloudX);
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (probeLabels[i] == FaceRegion::None) continue;
    ++a.probes;
    const auto nn = cloudIndex.nearest(probes[i].x.cast<double>(), 1);
    if (std::sqrt(nn[0].distance2) > a.hole) {
      a.hole = std::sqrt(nn[0].distance2);
      a.holeRegion = probeLabels[i];
      a.holeAt = probes[i].x.cast<double>();
    }
  }
  a.ok = a.probes > 0;
  return a;
}

inline void printFaceAccuracy(const char* what, const Cloud& cloud, const FaceAccuracy& a) {
  std::printf(
      "%s: %zu points (%zu in the face regions); distance to the mesh: RMS %.3f mm, median %.3f mm, 95th "
      "percentile %.3f mm, 99th %.3f mm, largest %.3f mm; largest hole: a face point %.2f mm from the cloud "
      "(%s; %zu probes)\n",
      what, cloud.size(), a.facePoints, a.rms * 1e3, a.median * 1e3, a.p95 * 1e3, a.p99 * 1e3, a.largest * 1e3,
      a.hole * 1e3, toString(a.holeRegion), a.probes);
}

}  // namespace skinlaser::test
