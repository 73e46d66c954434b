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

ScreenPoint projectToScreen(const ScreenView& view, const Eigen::Vector3d& x) {
  ScreenPoint out;
  const Eigen::Vector4d eye = view.view * x.homogeneous();
  const Eigen::Vector4d clip = view.projection * eye;
  out.depth = -eye.z();
  if (!(clip.w() > 1e-12)) return out;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  out.inFront = ndc.z() >= -1 && ndc.z() <= 1;
  out.pixel = {(ndc.x() + 1) * 0.5 * view.width, (1 - ndc.y()) * 0.5 * view.height};
  return out;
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
  // One matrix from world to clip (the same projection as projectToScreen), the depth from the view's row.
  const Eigen::Matrix4d toClip = view.projection * view.view;
  const Eigen::RowVector4d depthRow = -view.view.row(2);
  const double halfW = 0.5 * view.width, halfH = 0.5 * view.height;
  // Pixel and depth of a point in front of the eye and within the depth range; false otherwise.
  auto project = [&](const Eigen::Vector3f& xf, Eigen::Vector2d& pixel, double& depth) {
    if (!xf.allFinite()) return false;
    const Eigen::Vector4d x(xf.x(), xf.y(), xf.z(), 1.0);
    const Eigen::Vector4d clip = toClip * x;
    if (!(clip.w() > 1e-12)) return false;
    const double inv = 1.0 / clip.w();
    const double z = clip.z() * inv;
    if (!(z >= -1 && z <= 1)) return false;
    pixel = {(clip.x() * inv + 1) * halfW, (1 - clip.y() * inv) * halfH};
    depth = depthRow.dot(x);
    return true;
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
