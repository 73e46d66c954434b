#include "pipeline/paper_spath.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skinlaser {

namespace {

struct Local {
  double u = 0, v = 0;   ///< along the path, across it (image-plane coordinates of C, metres)
  Eigen::Vector3d x, n;  ///< in B
  Eigen::Vector3d nc;    ///< normal in C
};

/// cos of the tilt of `n` (in C) about the axis `axis` (0: x, 1: y) from the viewing direction -z.
double cosTilt(const Eigen::Vector3d& nc, int axis) {
  // The projection on the plane normal to `axis` (yz-plane for x), against the direction to the camera.
  Eigen::Vector2d p = axis == 0 ? Eigen::Vector2d(nc.y(), nc.z()) : Eigen::Vector2d(nc.x(), nc.z());
  const double len = p.norm();
  if (len < 1e-9) return 1.0;
  return std::clamp(-p.y() / len, 0.1, 1.0);  // steeper than about 84 degrees counts as 84
}

}  // namespace

Expected<PaperSPath> planPaperSPath(std::span<const SurfacePoint> region, const PaperSPathParams& params) {
  const double spot = params.spotDiameter;
  if (!std::isfinite(spot) || spot <= 0) return makeError(ErrorCode::InvalidArgument, "s-path: spot must be > 0");
  if (params.minKernelPoints < 1) return makeError(ErrorCode::InvalidArgument, "s-path: min kernel points < 1");
  if (region.empty()) return makeError(ErrorCode::Degenerate, "s-path: the region has no points");
  const Pose T_C_B = params.T_B_C.inverse();
  std::vector<Local> pts;
  pts.reserve(region.size());
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (std::size_t i = 0; i < region.size(); ++i) {
    const SurfacePoint& p = region[i];
    if (!p.x.allFinite()) return makeError(ErrorCode::InvalidArgument, "s-path: a region point is not finite");
    if (!p.n.allFinite() || p.n.squaredNorm() < 0.25f) {
      return makeError(ErrorCode::InvalidArgument,
                       "s-path: region point " + std::to_string(i) + " has no valid normal (estimate normals first)");
    }
    Local l;
    l.x = p.x.cast<double>();
    l.n = p.n.cast<double>().normalized();
    const Eigen::Vector3d c = T_C_B * l.x;
    l.nc = T_C_B.linear() * l.n;
    l.u = c.x();
    l.v = c.y();
    xmin = std::min(xmin, c.x());
    xmax = std::max(xmax, c.x());
    ymin = std::min(ymin, c.y());
    ymax = std::max(ymax, c.y());
    pts.push_back(l);
  }
  if (xmax - xmin < spot && ymax - ymin < spot) {
    return makeError(ErrorCode::Degenerate, "s-path: the region is smaller than one spot");
  }
  PaperSPath out;
  out.horizontal = params.direction == PathDirection::Horizontal ||
                   (params.direction == PathDirection::Auto && xmax - xmin >= ymax - ymin);
  const int across = out.horizontal ? 0 : 1;  // strips tilt about this camera axis
  if (!out.horizontal) {
    for (Local& l : pts) std::swap(l.u, l.v);
  }
  std::sort(pts.begin(), pts.end(), [](const Local& a, const Local& b) { return a.v < b.v; });
  const double vmax = pts.back().v;

  auto stripWidth = [&](double v0, double width) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const auto lo = std::lower_bound(pts.begin(), pts.end(), v0, [](const Local& l, double v) { return l.v < v; });
    for (auto it = lo; it != pts.end() && it->v < v0 + width; ++it) sum += it->nc;
    return sum.norm() > 1e-9 ? spot * cosTilt(sum.normalized(), across) : width;
  };
  bool forward = true;
  for (double v0 = pts.front().v; v0 <= vmax;) {
    // o_x from the cumulative normal of the spot-wide strip, then rebinned to one spot along the surface.
    const double width = stripWidth(v0, stripWidth(v0, spot));
    const double tilt = std::acos(std::clamp(width / spot, -1.0, 1.0));
    const auto lo = std::lower_bound(pts.begin(), pts.end(), v0, [](const Local& l, double v) { return l.v < v; });
    const auto hi = std::lower_bound(lo, pts.end(), v0 + width, [](const Local& l, double v) { return l.v < v; });
    std::vector<Local> strip(lo, hi);
    v0 += width;
    if (strip.empty()) continue;
    std::sort(strip.begin(), strip.end(), [](const Local& a, const Local& b) { return a.u < b.u; });
    std::vector<PathPoint> path;
    double step = spot * cosTilt(strip.front().nc, 1 - across);
    for (double u0 = strip.front().u; u0 <= strip.back().u;) {
      const auto a = std::lower_bound(strip.begin(), strip.end(), u0, [](const Local& l, double u) { return l.u < u; });
      const auto b = std::lower_bound(a, strip.end(), u0 + step, [](const Local& l, double u) { return l.u < u; });
      if (b - a < params.minKernelPoints) {
        ++out.skippedKernels;
        u0 += step;
        continue;
      }
      Eigen::Vector3d x = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), nc = Eigen::Vector3d::Zero();
      for (auto it = a; it != b; ++it) {
        x += it->x;
        n += it->n;
        nc += it->nc;
      }
      const double count = static_cast<double>(b - a);
      if (n.norm() > 1e-9) path.push_back({x / count, n.normalized()});
      u0 += step;
      if (nc.norm() > 1e-9) step = spot * cosTilt(nc.normalized(), 1 - across);  // the next kernel's width
    }
    if (path.empty()) continue;
    if (!forward) std::reverse(path.begin(), path.end());
    forward = !forward;
    out.strips.push_back(std::move(path));
    out.stripTilt.push_back(tilt);
  }
  return out;
}

}  // namespace skinlaser
