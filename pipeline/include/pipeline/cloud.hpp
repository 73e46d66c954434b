#pragma once
// The surface point {x, n, c} of the paper (position, unit normal, colour) and a cloud of them.
// One representation everywhere in the project; PCL types appear only inside the few translation
// units that call PCL, converted at their edges (pcl_convert.hpp).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace skinlaser {

using Rgb = std::array<std::uint8_t, 3>;

struct SurfacePoint {
  Eigen::Vector3f x = Eigen::Vector3f::Zero();  ///< position, metres
  Eigen::Vector3f n = Eigen::Vector3f::Zero();  ///< unit normal (zero when unknown)
  Rgb c = {0, 0, 0};                            ///< colour
};

struct Cloud {
  std::vector<SurfacePoint> points;
  /// Organized clouds (one point per camera pixel) have width * height == size and height > 1;
  /// invalid pixels hold NaN positions. Unorganized clouds have height == 1.
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  bool hasNormals = false;
  bool hasColors = false;
  /// Optional per-point label (segmentation); empty or one entry per point.
  std::vector<std::int32_t> labels;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool isOrganized() const { return height > 1 && std::size_t(width) * height == points.size(); }
};

/// True when x is finite in all three coordinates.
inline bool isFinite(const Eigen::Vector3f& v) {
  return v.allFinite();
}

/// Number of points with a finite position.
std::size_t countFinite(const Cloud& cloud);

/// A copy without the points whose position is not finite (the result is unorganized).
Cloud removeNonFinite(const Cloud& cloud);

/// Axis-aligned bounds of the finite points; returns false when there are none.
bool bounds(const Cloud& cloud, Eigen::Vector3f& lo, Eigen::Vector3f& hi);

}  // namespace skinlaser
