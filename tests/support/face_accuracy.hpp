#pragma once
// How well a reconstructed face matches the mesh it was scanned from: the point-to-plane distance of every
// point in the seven face regions (segmented with the frontal view) to the densely sampled mesh, and the
// largest hole (the mesh's face points farthest from the cloud). Shared by the reconstruction tests.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pipeline/face_regions.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/point_index.hpp"

namespace skinlaser::test {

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
  // Holes: every 20th mesh sample in the face regions and its distance to the cloud. The regions of all
  // samples, so that the frontal view's depth test sees the whole outer surface (a mesh's inner parts,
  // e.g. a mouth or nasal cavity, stay hidden behind it).
  auto truthRegions = segmentFace(truthInB, frontalLandmarks, frontal);
  if (!truthRegions) return a;
  std::vector<SurfacePoint> probes;
  std::vector<FaceRegion> probeLabels;
  for (std::size_t i = 0; i < truthInB.size(); i += 20) {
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
