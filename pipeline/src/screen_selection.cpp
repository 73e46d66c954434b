#include "pipeline/screen_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/face_regions.hpp"

namespace skinlaser {

ScreenView screenViewFromCamera(const CameraIntrinsics& k, const Pose& T_W_C, double nearPlane, double farPlane) {
  ScreenView v;
  v.width = k.width;
  v.height = k.height;
  // Eye frame = camera frame turned about x by 180 degrees (eye y up, looking along -z).
  Eigen::Matrix4d flip = Eigen::Matrix4d::Identity();
  flip(1, 1) = -1;
  flip(2, 2) = -1;
  v.view = flip * T_W_C.inverse().matrix();
  const double w = k.width, h = k.height, n = nearPlane, f = farPlane;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2 * k.fx / w;
  p(0, 2) = 1 - 2 * k.cx / w;
  p(1, 1) = 2 * k.fy / h;
  p(1, 2) = 2 * k.cy / h - 1;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2 * f * n / (f - n);
  p(3, 2) = -1;
  v.projection = p;
  return v;
}

namespace {

/// World -> screen in one matrix (clip = P V x), the depth from the view's third row.
class ScreenProjector {
 public:
  explicit ScreenProjector(const ScreenView& view)
      : m_toClip(view.projection * view.view),
        m_depthRow(-view.view.row(2)),
        m_halfW(0.5 * view.width),
        m_halfH(0.5 * view.height) {}

  ScreenPoint operator()(const Eigen::Vector3d& p) const {
    ScreenPoint out;
    const Eigen::Vector4d x = p.homogeneous();
    const Eigen::Vector4d clip = m_toClip * x;
    out.depth = m_depthRow.dot(x);
    if (!(clip.w() > 1e-12)) return out;
    const double inv = 1.0 / clip.w(), z = clip.z() * inv;
    out.inFront = z >= -1 && z <= 1;
    out.pixel = {(clip.x() * inv + 1) * m_halfW, (1 - clip.y() * inv) * m_halfH};
    return out;
  }

 private:
  Eigen::Matrix4d m_toClip;
  Eigen::RowVector4d m_depthRow;
  double m_halfW, m_halfH;
};

}  // namespace

ScreenPoint projectToScreen(const ScreenView& view, const Eigen::Vector3d& x) {
  return ScreenProjector(view)(x);
}

Expected<std::vector<std::uint8_t>> selectInPolygon(std::span<const SurfacePoint> points,
                                                    std::span<const Eigen::Vector2d> polygon, const ScreenView& view,
                                                    const ScreenSelectionParams& params) {
  if (polygon.size() < 3) return makeError(ErrorCode::InvalidArgument, "selection: the polygon needs 3 or more points");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Eigen::Vector2d& p : polygon) {
    if (!p.allFinite()) return makeError(ErrorCode::InvalidArgument, "selection: a polygon vertex is not finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if ((hi - lo).minCoeff() <= 0) return makeError(ErrorCode::Degenerate, "selection: the polygon encloses no area");
  if (view.width <= 0 || view.height <= 0 || !view.view.allFinite() || !view.projection.allFinite()) {
    return makeError(ErrorCode::InvalidArgument, "selection: the view is not valid");
  }
  if (params.depthCell < 1 || !(params.depthTolerance >= 0)) {
    return makeError(ErrorCode::InvalidArgument, "selection: depth cell must be >= 1 px and tolerance >= 0");
  }
  const ScreenProjector projector(view);
  // Pixel and depth of a finite point in front of the eye and within the depth range; false otherwise.
  auto project = [&](const Eigen::Vector3f& x, Eigen::Vector2d& pixel, double& depth) {
    if (!x.allFinite()) return false;
    const ScreenPoint s = projector(x.cast<double>());
    pixel = s.pixel;
    depth = s.depth;
    return s.inFront;
  };
  const PolygonBands inside(polygon);
  auto inPolygon = [&](const Eigen::Vector2d& q) {
    return q.x() >= lo.x() && q.y() >= lo.y() && q.x() <= hi.x() && q.y() <= hi.y() && inside.inside(q);
  };
  const auto n = static_cast<std::ptrdiff_t>(points.size());
  std::vector<std::uint8_t> mask(points.size(), 0);
  if (!params.visibleOnly) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      Eigen::Vector2d q;
      double depth = 0;
      if (project(points[static_cast<std::size_t>(i)].x, q, depth) && inPolygon(q))
        mask[static_cast<std::size_t>(i)] = 1;
    }
    return mask;
  }
  // Visible only: the nearest depth in each cell of the view first, then the points inside that are near it.
  const int cell = params.depthCell;
  const int gw = view.width / cell + 1, gh = view.height / cell + 1;
  auto cellOf = [&](const Eigen::Vector2d& px) {
    if (px.x() < 0 || px.y() < 0 || px.x() >= view.width || px.y() >= view.height) return -1;
    return static_cast<int>(px.y()) / cell * gw + static_cast<int>(px.x()) / cell;
  };
  std::vector<int> cells(points.size(), -1);
  std::vector<float> depths(points.size(), 0.0f);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    Eigen::Vector2d q;
    double depth = 0;
    const auto k = static_cast<std::size_t>(i);
    if (!project(points[k].x, q, depth)) continue;
    cells[k] = cellOf(q);
    depths[k] = static_cast<float>(depth);
    if (cells[k] >= 0 && inPolygon(q)) mask[k] = 1;
  }
  std::vector<float> zbuf(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh),
                          std::numeric_limits<float>::infinity());
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (cells[k] >= 0)
      zbuf[static_cast<std::size_t>(cells[k])] = std::min(zbuf[static_cast<std::size_t>(cells[k])], depths[k]);
  }
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (mask[k] && depths[k] > zbuf[static_cast<std::size_t>(cells[k])] + params.depthTolerance) mask[k] = 0;
  }
  return mask;
}

}  // namespace skinlaser
