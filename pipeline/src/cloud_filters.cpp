// PCL's normal estimation, statistical outlier removal and voxel grid (one of the few translation units
// with PCL headers).
#include "pipeline/cloud_filters.hpp"

#include <pcl/common/common.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "pcl_convert.hpp"
#include "pipeline/point_index.hpp"

namespace skinlaser {

namespace {

using detail::fromPcl;
using detail::PclCloud;
using detail::PclPoint;
using detail::toPcl;

Expected<PclCloud::Ptr> finitePcl(const Cloud& cloud, const char* step) {
  PclCloud::Ptr pcl = toPcl(cloud);
  if (pcl->empty()) return makeError(ErrorCode::Degenerate, std::string(step) + ": the cloud has no finite point");
  return pcl;
}

}  // namespace

Expected<Cloud> estimateNormals(const Cloud& cloud, std::span<const Eigen::Vector3d> viewpoints,
                                const NormalParams& params) {
  if (!(params.radius > 0)) return makeError(ErrorCode::InvalidArgument, "normals: the radius must be > 0");
  if (viewpoints.empty()) return makeError(ErrorCode::InvalidArgument, "normals: no viewpoint to orient them by");
  for (const Eigen::Vector3d& v : viewpoints) {
    if (!v.allFinite()) return makeError(ErrorCode::InvalidArgument, "normals: a viewpoint is not finite");
  }
  auto in = finitePcl(cloud, "normals");
  if (!in) return tl::unexpected(in.error());
  pcl::NormalEstimationOMP<PclPoint, pcl::Normal> ne;
  ne.setInputCloud(*in);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PclPoint>>());
  ne.setRadiusSearch(params.radius);
  ne.setNumberOfThreads(0);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  PclCloud kept;
  kept.reserve((*in)->size());
  pcl::search::KdTree<PclPoint> tree;
  tree.setInputCloud(*in);
  std::vector<int> idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < (*in)->size(); ++i) {
    const pcl::Normal& n = normals[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z)) continue;
    PclPoint p = (**in)[i];
    if (params.minNeighbours > 0 &&
        tree.radiusSearch(p, params.radius, idx, d2, static_cast<unsigned>(params.minNeighbours)) <
            params.minNeighbours) {
      continue;
    }
    Eigen::Vector3d normal(n.normal_x, n.normal_y, n.normal_z);
    const Eigen::Vector3d x(p.x, p.y, p.z);
    double facing = 0;
    for (const Eigen::Vector3d& v : viewpoints) facing += normal.dot((v - x).normalized());
    if (facing < 0) normal = -normal;
    p.normal_x = static_cast<float>(normal.x());
    p.normal_y = static_cast<float>(normal.y());
    p.normal_z = static_cast<float>(normal.z());
    kept.push_back(p);
  }
  if (kept.empty()) {
    return makeError(ErrorCode::Degenerate, "normals: no point has " + std::to_string(params.minNeighbours) +
                                                " neighbours within " + std::to_string(params.radius * 1e3) + " mm");
  }
  return fromPcl(kept, cloud, true);
}

Expected<Cloud> removeOutliers(const Cloud& cloud, const OutlierParams& params) {
  if (params.neighbours < 1 || !(params.stddevs > 0)) {
    return makeError(ErrorCode::InvalidArgument, "outlier removal: k must be >= 1 and the deviations > 0");
  }
  auto in = finitePcl(cloud, "outlier removal");
  if (!in) return tl::unexpected(in.error());
  pcl::StatisticalOutlierRemoval<PclPoint> sor;
  sor.setInputCloud(*in);
  sor.setMeanK(params.neighbours);
  sor.setStddevMulThresh(params.stddevs);
  PclCloud out;
  sor.filter(out);
  return fromPcl(out, cloud, cloud.hasNormals);
}

Expected<Cloud> voxelDownsample(const Cloud& cloud, double leaf) {
  if (!(leaf > 0)) return makeError(ErrorCode::InvalidArgument, "voxel grid: the leaf must be > 0");
  auto in = finitePcl(cloud, "voxel grid");
  if (!in) return tl::unexpected(in.error());
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(**in, lo, hi);
  const double cells = std::ceil((hi.x() - lo.x()) / leaf + 1) * std::ceil((hi.y() - lo.y()) / leaf + 1) *
                       std::ceil((hi.z() - lo.z()) / leaf + 1);
  if (cells > 2e9) {
    return makeError(ErrorCode::InvalidArgument, "voxel grid: a " + std::to_string(leaf * 1e3) +
                                                     " mm leaf over this cloud's extent needs too many voxels");
  }
  pcl::VoxelGrid<PclPoint> grid;
  grid.setInputCloud(*in);
  grid.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  grid.setDownsampleAllData(true);
  PclCloud out;
  grid.filter(out);
  if (cloud.hasNormals) {
    for (PclPoint& p : out) {
      Eigen::Vector3f n(p.normal_x, p.normal_y, p.normal_z);
      if (n.norm() > 1e-6) n.normalize();
      p.normal_x = n.x();
      p.normal_y = n.y();
      p.normal_z = n.z();
    }
  }
  return fromPcl(out, cloud, cloud.hasNormals);
}

Expected<Cloud> projectToLocalPlanes(const Cloud& samples, const Cloud& support, double radius) {
  if (!(radius > 0)) return makeError(ErrorCode::InvalidArgument, "plane projection: the radius must be > 0");
  std::vector<Eigen::Vector3d> supportX;
  for (const SurfacePoint& p : support.points) {
    if (p.x.allFinite()) supportX.push_back(p.x.cast<double>());
  }
  Cloud out;
  out.hasColors = samples.hasColors;
  out.hasNormals = true;
  for (const SurfacePoint& p : samples.points) {
    if (p.x.allFinite()) out.points.push_back(p);
  }
  if (supportX.empty() || out.points.empty()) {
    return makeError(ErrorCode::Degenerate, "plane projection: no finite sample or support point");
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  const PointIndex index(supportX);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(out.points.size()); ++si) {
    SurfacePoint& p = out.points[static_cast<std::size_t>(si)];
    const Eigen::Vector3d x = p.x.cast<double>();
    const auto near = index.withinRadius(x, radius);
    if (near.size() < 6) continue;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Neighbor& nb : near) c += supportX[nb.index];
    c /= double(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Neighbor& nb : near) {
      const Eigen::Vector3d d = supportX[nb.index] - c;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d m = eig.eigenvectors().col(0);
    if (p.n.allFinite() && m.dot(p.n.cast<double>()) < 0) m = -m;
    p.x = (x + m * m.dot(c - x)).cast<float>();
    p.n = m.cast<float>();
  }
  return out;
}

}  // namespace skinlaser
