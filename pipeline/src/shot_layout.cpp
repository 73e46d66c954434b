#include "pipeline/shot_layout.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "pipeline/point_index.hpp"
#include "pipeline/surface_distance.hpp"

namespace skinlaser {

namespace {

/// A height profile h(x) over [x0, x0 + bins * bin], with the arc length along it, so that distances
/// along the surface convert to coordinates and back. Empty bins are interpolated (flat beyond the ends).
class Profile {
 public:
  Profile(const std::vector<std::pair<double, double>>& xh, double x0, double x1, double bin) : m_x0(x0), m_bin(bin) {
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil((x1 - x0) / bin)));
    std::vector<double> sum(n, 0.0);
    std::vector<int> count(n, 0);
    for (const auto& [x, h] : xh) {
      const auto i = static_cast<std::size_t>(std::clamp((x - x0) / bin, 0.0, static_cast<double>(n - 1)));
      sum[i] += h;
      ++count[i];
    }
    m_h.assign(n, 0.0);
    std::ptrdiff_t last = -1;
    for (std::size_t i = 0; i < n; ++i) {
      if (count[i] == 0) continue;
      m_h[i] = sum[i] / count[i];
      if (last < 0) {
        for (std::size_t k = 0; k < i; ++k) m_h[k] = m_h[i];
      } else {
        for (auto k = static_cast<std::size_t>(last) + 1; k < i; ++k) {
          const double w = static_cast<double>(k - static_cast<std::size_t>(last)) /
                           static_cast<double>(i - static_cast<std::size_t>(last));
          m_h[k] = (1 - w) * m_h[static_cast<std::size_t>(last)] + w * m_h[i];
        }
      }
      last = static_cast<std::ptrdiff_t>(i);
    }
    if (last >= 0) {
      for (auto k = static_cast<std::size_t>(last) + 1; k < n; ++k) m_h[k] = m_h[static_cast<std::size_t>(last)];
    }
    // Arc length at bin centres; the first centre is at arc length bin / 2 from x0.
    m_arc.assign(n, 0.0);
    m_arc[0] = 0.5 * bin;
    for (std::size_t i = 1; i < n; ++i) m_arc[i] = m_arc[i - 1] + std::hypot(bin, m_h[i] - m_h[i - 1]);
    m_total = m_arc[n - 1] + 0.5 * bin;
  }

  double total() const { return m_total; }
  double heightAt(double x) const {
    const double f = std::clamp((x - m_x0) / m_bin - 0.5, 0.0, static_cast<double>(m_h.size() - 1));
    const auto i = static_cast<std::size_t>(f);
    const std::size_t j = std::min(i + 1, m_h.size() - 1);
    return m_h[i] + (f - static_cast<double>(i)) * (m_h[j] - m_h[i]);
  }
  /// The coordinate at arc length `s` from x0.
  double xAtArc(double s) const {
    if (s <= m_arc.front()) return m_x0 + s;  // first half bin: flat
    if (s >= m_arc.back()) return m_x0 + (static_cast<double>(m_h.size()) - 0.5) * m_bin + (s - m_arc.back());
    const auto it = std::upper_bound(m_arc.begin(), m_arc.end(), s);
    const auto j = static_cast<std::size_t>(it - m_arc.begin());
    const std::size_t i = j - 1;
    const double w = (s - m_arc[i]) / (m_arc[j] - m_arc[i]);
    return m_x0 + (static_cast<double>(i) + 0.5 + w) * m_bin;
  }

 private:
  double m_x0, m_bin, m_total = 0;
  std::vector<double> m_h, m_arc;
};

}  // namespace

const char* toString(ShotPattern pattern) {
  return pattern == ShotPattern::Hex ? "hex" : "s-path";
}

Expected<RegionShotLayout> layoutShots(std::span<const SurfacePoint> region, std::span<const SurfacePoint> others,
                                       const ShotLayoutParams& params) {
  const double spot = params.spotDiameter;
  if (!std::isfinite(spot) || spot <= 0) return makeError(ErrorCode::InvalidArgument, "shot layout: spot must be > 0");
  if (!(params.kernelRadius > 0) || !(params.profileBin > 0) || params.rimSamples < 4 ||
      !(params.spacingMargin >= 0 && params.spacingMargin < 0.5)) {
    return makeError(ErrorCode::InvalidArgument, "shot layout: kernel radius, profile bin and rim samples invalid");
  }
  if (region.size() < 10) {
    return makeError(ErrorCode::Degenerate,
                     "shot layout: the region has " + std::to_string(region.size()) + " points (at least 10 needed)");
  }
  std::vector<Eigen::Vector3d> pos(region.size()), nrm(region.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), meanNormal = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < region.size(); ++i) {
    pos[i] = region[i].x.cast<double>();
    nrm[i] = region[i].n.cast<double>();
    if (!pos[i].allFinite()) return makeError(ErrorCode::InvalidArgument, "shot layout: a region point is not finite");
    if (!nrm[i].allFinite() || nrm[i].squaredNorm() < 0.25) {
      return makeError(ErrorCode::InvalidArgument, "shot layout: region point " + std::to_string(i) +
                                                       " has no valid normal (estimate normals first)");
    }
    centroid += pos[i];
    meanNormal += nrm[i];
  }
  centroid /= static_cast<double>(region.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pos) cov += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(meanNormal) < 0) n = -n;
  const Eigen::Vector3d e1 = eig.eigenvectors().col(2), e2 = n.cross(e1);

  // Rows along the direction that leaves the region narrowest across the rows.
  RegionShotLayout out;
  double bestWidth = std::numeric_limits<double>::infinity();
  for (int deg = 0; deg < 180; deg += 3) {
    const double th = deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d a = std::cos(th) * e1 + std::sin(th) * e2;
    const Eigen::Vector3d b = n.cross(a);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& p : pos) {
      const double t = (p - centroid).dot(b);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (hi - lo < bestWidth - 1e-9) {
      bestWidth = hi - lo;
      out.rowDirection = a;
      out.stackDirection = b;
    }
  }
  const Eigen::Vector3d a = out.rowDirection, b = out.stackDirection;

  std::vector<double> s(pos.size()), t(pos.size()), h(pos.size());
  double smin = std::numeric_limits<double>::infinity(), smax = -smin, tmin = smin, tmax = -smin;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const Eigen::Vector3d d = pos[i] - centroid;
    s[i] = d.dot(a);
    t[i] = d.dot(b);
    h[i] = d.dot(n);
    smin = std::min(smin, s[i]);
    smax = std::max(smax, s[i]);
    tmin = std::min(tmin, t[i]);
    tmax = std::max(tmax, t[i]);
  }
  if (smax - smin < spot || tmax - tmin < spot) {
    return makeError(ErrorCode::Degenerate, "shot layout: the region (" + std::to_string((smax - smin) * 1e3) + " x " +
                                                std::to_string((tmax - tmin) * 1e3) + " mm) is smaller than one spot");
  }

  const PointIndex regionIndex(pos);
  std::vector<Eigen::Vector3d> otherPos;
  otherPos.reserve(others.size());
  for (const SurfacePoint& p : others) {
    if (p.x.allFinite()) otherPos.push_back(p.x.cast<double>());
  }
  const PointIndex otherIndex(otherPos);
  {
    std::vector<double> nn;
    const std::size_t step = std::max<std::size_t>(1, pos.size() / 2000);
    for (std::size_t i = 0; i < pos.size(); i += step) {
      const auto k = regionIndex.nearest(pos[i], 2);
      if (k.size() == 2) nn.push_back(std::sqrt(k[1].distance2));
    }
    std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
    out.pointSpacing = nn.empty() ? 0.0 : nn[nn.size() / 2];
  }
  const double tolerance = std::max(params.supportTolerance, 0.75 * out.pointSpacing);
  const double r = 0.5 * spot;

  auto diskInside = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& nc) {
    Eigen::Vector3d u = a - a.dot(nc) * nc;
    if (u.norm() < 1e-6) u = b - b.dot(nc) * nc;
    u.normalize();
    const Eigen::Vector3d v = nc.cross(u);
    for (int m = 0; m < params.rimSamples; ++m) {
      const double phi = 2 * std::numbers::pi * m / params.rimSamples;
      const Eigen::Vector3d q = c + r * (std::cos(phi) * u + std::sin(phi) * v);
      const auto mine = regionIndex.nearest(q, 1);
      if (mine.empty() || std::sqrt(mine[0].distance2) > tolerance) return false;
      const auto other = otherIndex.nearest(q, 1);
      if (!other.empty() && other[0].distance2 < mine[0].distance2) return false;
    }
    return true;
  };

  const double step = spot * (1.0 + params.spacingMargin);
  const double pitch = (params.pattern == ShotPattern::Hex ? std::sqrt(3.0) / 2 : 1.0) * step;
  const double shift = params.pattern == ShotPattern::Hex ? step / 2 : 0.0;
  std::vector<std::pair<double, double>> th;
  th.reserve(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) th.emplace_back(t[i], h[i]);
  const Profile across(th, tmin, tmax, params.profileBin);

  std::vector<LayoutShot> ordered;
  bool forward = true;
  for (int k = 0;; ++k) {
    const double arc = r + k * pitch;
    if (arc > across.total() + 1e-9) break;
    ++out.rows;
    const double tk = across.xAtArc(arc);
    std::vector<std::pair<double, double>> sh;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      if (std::abs(t[i] - tk) <= 0.5 * pitch) sh.emplace_back(s[i], h[i]);
    }
    if (sh.empty()) continue;
    const Profile along(sh, smin, smax, params.profileBin);
    std::vector<LayoutShot> row;
    for (int j = 0;; ++j) {
      const double m = r + (k % 2 ? shift : 0.0) + j * step;
      if (m > along.total() + 1e-9) break;
      const double sj = along.xAtArc(m);
      const Eigen::Vector3d site = centroid + sj * a + tk * b + along.heightAt(sj) * n;
      ++out.candidates;
      const auto kernel = regionIndex.withinRadius(site, params.kernelRadius);
      if (kernel.empty()) {
        ++out.rejectedOutside;
        continue;
      }
      Eigen::Vector3d p = Eigen::Vector3d::Zero(), q = Eigen::Vector3d::Zero();
      for (const Neighbor& nb : kernel) {
        p += pos[nb.index];
        q += nrm[nb.index];
      }
      p /= static_cast<double>(kernel.size());
      if (q.norm() < 1e-9) {
        ++out.rejectedOutside;
        continue;
      }
      q.normalize();
      p = site + (p - site).dot(q) * q;  // onto the kernel's surface along its normal: the lattice site stays
      if (params.disksInside && !diskInside(p, q)) {
        ++out.rejectedOutside;
        continue;
      }
      row.push_back({p, q, k});
    }
    if (row.empty()) continue;
    if (!forward) std::reverse(row.begin(), row.end());
    forward = !forward;
    ordered.insert(ordered.end(), row.begin(), row.end());
  }

  // No two disks overlap: drop a shot nearer than one spot (along the surface) to one already kept.
  const double minDistance = spot * (1.0 - 1e-6);
  for (const LayoutShot& shot : ordered) {
    bool clear = true;
    for (const LayoutShot& kept : out.shots) {
      if ((kept.position - shot.position).squaredNorm() < spot * spot * 1.1 &&
          surfaceDistance(kept.position, kept.normal, shot.position, shot.normal) < minDistance) {
        clear = false;
        break;
      }
    }
    if (clear) {
      out.shots.push_back(shot);
    } else {
      ++out.rejectedSpacing;
    }
  }
  return out;
}

}  // namespace skinlaser
