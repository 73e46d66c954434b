// PointIndex on nanoflann's k-d tree (header-only; Debian libnanoflann-dev). Queries on a built tree only
// read it, so concurrent queries are safe; each query uses its own result buffers. (PCL's FLANN tree
// opens an OpenMP parallel region for every single query, which costs more than the search itself when
// queries come one at a time, as in ICP.)
#include "pipeline/point_index.hpp"

#include <cmath>
#include <nanoflann.hpp>

namespace skinlaser {

namespace {

/// nanoflann's dataset adaptor over the finite points.
struct PointSet {
  std::vector<Eigen::Vector3d> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointSet>, PointSet, 3, std::uint32_t>;

}  // namespace

struct PointIndex::Impl {
  PointSet set;
  std::vector<std::uint32_t> original;  ///< tree index -> caller's index (non-finite points left out)
  std::unique_ptr<Tree> tree;
};

PointIndex::PointIndex(std::span<const Eigen::Vector3d> points) : m_impl(std::make_unique<Impl>()) {
  m_impl->set.points.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    m_impl->set.points.push_back(points[i]);
    m_impl->original.push_back(static_cast<std::uint32_t>(i));
  }
  if (!m_impl->set.points.empty()) {
    m_impl->tree = std::make_unique<Tree>(3, m_impl->set, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    m_impl->tree->buildIndex();
  }
}

PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

std::size_t PointIndex::size() const {
  return m_impl->original.size();
}

std::vector<Neighbor> PointIndex::withinRadius(const Eigen::Vector3d& query, double radius) const {
  if (!m_impl->tree || !query.allFinite() || !(radius > 0)) return {};
  std::vector<std::pair<std::uint32_t, double>> matches;
  nanoflann::SearchParams params;
  params.sorted = true;  // nearest first
  m_impl->tree->radiusSearch(query.data(), radius * radius, matches, params);
  std::vector<Neighbor> out;
  out.reserve(matches.size());
  for (const auto& [i, d2] : matches) out.push_back({m_impl->original[i], d2});
  return out;
}

std::vector<Neighbor> PointIndex::nearest(const Eigen::Vector3d& query, std::size_t k) const {
  if (!m_impl->tree || !query.allFinite() || k == 0) return {};
  k = std::min(k, size());
  std::vector<std::uint32_t> idx(k);
  std::vector<double> d2(k);
  const std::size_t found = m_impl->tree->knnSearch(query.data(), k, idx.data(), d2.data());
  std::vector<Neighbor> out;
  out.reserve(found);
  for (std::size_t i = 0; i < found; ++i) out.push_back({m_impl->original[idx[i]], d2[i]});
  return out;
}

std::optional<Neighbor> PointIndex::nearestPoint(const Eigen::Vector3d& query) const {
  if (!m_impl->tree || !query.allFinite()) return std::nullopt;
  std::uint32_t idx = 0;
  double d2 = 0;
  if (m_impl->tree->knnSearch(query.data(), 1, &idx, &d2) != 1) return std::nullopt;
  return Neighbor{m_impl->original[idx], d2};
}

std::optional<Neighbor> PointIndex::nearestWithin(const Eigen::Vector3d& query, double radius) const {
  if (!m_impl->tree || !query.allFinite() || !(radius > 0)) return std::nullopt;
  std::uint32_t idx = 0;
  double d2 = 0;
  nanoflann::KNNResultSet<double, std::uint32_t> result(1);
  result.init(&idx, &d2);
  d2 = radius * radius;  // the result set's worst distance: the search prunes every branch beyond it
  m_impl->tree->findNeighbors(result, query.data(), nanoflann::SearchParams());
  if (result.size() != 1 || !(d2 < radius * radius)) return std::nullopt;
  return Neighbor{m_impl->original[idx], d2};
}

}  // namespace skinlaser
