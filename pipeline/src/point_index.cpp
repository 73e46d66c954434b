// PointIndex on PCL's k-d tree (FLANN). Queries on a built tree only read it, so concurrent queries are
// safe; each query uses its own result buffers.
#include "pipeline/point_index.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <cmath>

namespace skinlaser {

struct PointIndex::Impl {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  std::vector<std::uint32_t> original;  ///< tree index -> caller's index (non-finite points left out)
  bool empty = true;
};

PointIndex::PointIndex(std::span<const Eigen::Vector3d> points) : m_impl(std::make_unique<Impl>()) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& p = points[i];
    if (!p.allFinite()) continue;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    m_impl->original.push_back(static_cast<std::uint32_t>(i));
  }
  if (!cloud->empty()) {
    m_impl->tree.setInputCloud(cloud);
    m_impl->empty = false;
  }
}

PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

std::size_t PointIndex::size() const {
  return m_impl->original.size();
}

namespace {

std::vector<Neighbor> collect(const std::vector<std::uint32_t>& original, const pcl::Indices& idx,
                              const std::vector<float>& d2) {
  std::vector<Neighbor> out;
  out.reserve(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    out.push_back({original[static_cast<std::size_t>(idx[i])], static_cast<double>(d2[i])});
  }
  return out;
}

}  // namespace

std::vector<Neighbor> PointIndex::withinRadius(const Eigen::Vector3d& query, double radius) const {
  if (m_impl->empty || !query.allFinite() || !(radius > 0)) return {};
  pcl::Indices idx;
  std::vector<float> d2;
  const pcl::PointXYZ q(static_cast<float>(query.x()), static_cast<float>(query.y()), static_cast<float>(query.z()));
  m_impl->tree.radiusSearch(q, radius, idx, d2);  // sorted nearest first (KdTreeFLANN's default)
  return collect(m_impl->original, idx, d2);
}

std::vector<Neighbor> PointIndex::nearest(const Eigen::Vector3d& query, std::size_t k) const {
  if (m_impl->empty || !query.allFinite() || k == 0) return {};
  pcl::Indices idx;
  std::vector<float> d2;
  const pcl::PointXYZ q(static_cast<float>(query.x()), static_cast<float>(query.y()), static_cast<float>(query.z()));
  m_impl->tree.nearestKSearch(q, static_cast<int>(std::min(k, size())), idx, d2);
  return collect(m_impl->original, idx, d2);
}

}  // namespace skinlaser
