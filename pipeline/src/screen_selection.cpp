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
  std::vector<ScreenPoint> screen(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].x.allFinite()) screen[i] = projectToScreen(view, points[i].x.cast<double>());
  }
  const int cell = params.depthCell;
  const int gw = view.width / cell + 1, gh = view.height / cell + 1;
  auto cellOf = [&](const Eigen::Vector2d& px) {
    if (px.x() < 0 || px.y() < 0 || px.x() >= view.width || px.y() >= view.height) return -1;
    return static_cast<int>(px.y()) / cell * gw + static_cast<int>(px.x()) / cell;
  };
  std::vector<float> zbuf;
  if (params.visibleOnly) {
    zbuf.assign(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), std::numeric_limits<float>::infinity());
    for (const ScreenPoint& s : screen) {
      const int c = s.inFront ? cellOf(s.pixel) : -1;
      if (c >= 0)
        zbuf[static_cast<std::size_t>(c)] = std::min(zbuf[static_cast<std::size_t>(c)], static_cast<float>(s.depth));
    }
  }
  std::vector<std::uint8_t> mask(points.size(), 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(points.size()); ++si) {
    const auto i = static_cast<std::size_t>(si);
    const ScreenPoint& s = screen[i];
    if (!s.inFront) continue;
    const Eigen::Vector2d& q = s.pixel;
    if (q.x() < lo.x() || q.y() < lo.y() || q.x() > hi.x() || q.y() > hi.y()) continue;
    if (!insidePolygon(polygon, q)) continue;
    if (params.visibleOnly) {
      const int c = cellOf(q);
      if (c < 0 || s.depth > zbuf[static_cast<std::size_t>(c)] + params.depthTolerance) continue;
    }
    mask[i] = 1;
  }
  return mask;
}

}  // namespace skinlaser
