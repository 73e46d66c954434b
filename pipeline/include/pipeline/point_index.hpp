#pragma once
// Nearest-neighbour queries over a fixed set of 3D points (nanoflann's k-d tree inside, exact L2). Built once,
// then queried from any number of threads.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace skinlaser {

struct Neighbor {
  std::uint32_t index = 0;  ///< into the points the index was built from
  double distance2 = 0;     ///< squared distance, m^2
};

class PointIndex {
 public:
  /// Indexes the points (copied). Non-finite points are left out of every answer.
  explicit PointIndex(std::span<const Eigen::Vector3d> points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;

  std::size_t size() const;
  /// Every indexed point within `radius` of `query`, nearest first.
  std::vector<Neighbor> withinRadius(const Eigen::Vector3d& query, double radius) const;
  /// The k nearest indexed points, nearest first (fewer when the index holds fewer).
  std::vector<Neighbor> nearest(const Eigen::Vector3d& query, std::size_t k) const;
  /// The nearest indexed point (none when the index is empty or the query not finite); allocates nothing.
  std::optional<Neighbor> nearestPoint(const Eigen::Vector3d& query) const;
  /// The nearest indexed point nearer than `radius` (none when there is none); allocates nothing, and
  /// searches only that far.
  std::optional<Neighbor> nearestWithin(const Eigen::Vector3d& query, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser
