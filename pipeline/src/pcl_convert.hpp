#pragma once
// The project's cloud to and from PCL's point type, for the few translation units that call PCL (cloud
// filters, point-to-plane ICP). Not part of the public API.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <memory>

#include "pipeline/cloud.hpp"

namespace skinlaser::detail {

using PclPoint = pcl::PointXYZRGBNormal;
using PclCloud = pcl::PointCloud<PclPoint>;

/// The finite points of `cloud` (the result is dense).
inline PclCloud::Ptr toPcl(const Cloud& cloud) {
  auto out = std::make_shared<PclCloud>();
  out->reserve(cloud.size());
  for (const SurfacePoint& p : cloud.points) {
    if (!p.x.allFinite()) continue;
    PclPoint q;
    q.x = p.x.x();
    q.y = p.x.y();
    q.z = p.x.z();
    q.normal_x = p.n.x();
    q.normal_y = p.n.y();
    q.normal_z = p.n.z();
    q.r = p.c[0];
    q.g = p.c[1];
    q.b = p.c[2];
    q.a = 255;
    out->push_back(q);
  }
  out->is_dense = true;
  return out;
}

/// Back to the project's cloud (unorganized), colours flagged as `like`'s.
inline Cloud fromPcl(const PclCloud& in, const Cloud& like, bool hasNormals) {
  Cloud out;
  out.hasColors = like.hasColors;
  out.hasNormals = hasNormals;
  out.points.reserve(in.size());
  for (const PclPoint& q : in) {
    SurfacePoint p;
    p.x = Eigen::Vector3f(q.x, q.y, q.z);
    p.n = hasNormals ? Eigen::Vector3f(q.normal_x, q.normal_y, q.normal_z) : Eigen::Vector3f::Zero();
    p.c = {q.r, q.g, q.b};
    out.points.push_back(p);
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace skinlaser::detail
