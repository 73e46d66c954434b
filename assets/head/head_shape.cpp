#include "head_shape.hpp"

#include <algorithm>
#include <cmath>

namespace skinlaser::assets {

namespace {

double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}
double smax(double a, double b, double k) {
  return -smin(-a, -b, k);
}

/// Approximate signed distance to a super-ellipsoid with exponent q.
double superEllipsoid(const Eigen::Vector3d& d, const Eigen::Vector3d& r, double q) {
  const double s = std::pow(std::abs(d.x() / r.x()), q) + std::pow(std::abs(d.y() / r.y()), q) +
                   std::pow(std::abs(d.z() / r.z()), q);
  return (std::pow(s, 1.0 / q) - 1.0) * r.minCoeff();
}

double superEllipse(double dx, double dz, double rx, double rz, double q) {
  const double s = std::pow(std::abs(dx / rx), q) + std::pow(std::abs(dz / rz), q);
  return (std::pow(s, 1.0 / q) - 1.0) * std::min(rx, rz);
}

double gauss(double d2, double sigma) {
  return std::exp(-d2 / (2.0 * sigma * sigma));
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// Squared distance from p to the polyline through landmarks first..last.
double polylineDistance2(const Eigen::Vector2d& p, const Landmarks2d& l, int first, int last, Eigen::Vector2d offset) {
  double best = 1e9;
  for (int i = first; i < last; ++i) {
    const Eigen::Vector2d a = l[i] + offset, b = l[i + 1] + offset;
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * ab)).squaredNorm());
  }
  return best;
}

}  // namespace

HeadShape::HeadShape(const HeadLayout& layout) : m_layout(layout) {
  m_chinY = lm(8).y();
  m_crownY = m_chinY + 0.23;  // chin to crown
  // Cranium: its top is the crown; its centre sits a little above the eye line.
  m_craniumCenterY = 0.012;
  m_craniumRadiusY = m_crownY - m_craniumCenterY;
}

double HeadShape::jawHalfWidth(double y) const {
  // Jaw contour 0..8 (subject's right side) averaged with its mirror is already symmetric.
  if (y >= lm(0).y()) return std::abs(lm(0).x());
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector2d a = lm(i), b = lm(i + 1);
    if (y <= a.y() && y >= b.y()) {
      const double t = (a.y() - y) / std::max(a.y() - b.y(), 1e-9);
      return std::abs(a.x()) * (1 - t) + std::abs(b.x()) * t;
    }
  }
  return std::abs(lm(7).x()) * 0.6;
}

double HeadShape::base(const Eigen::Vector3d& p) const {
  // Cranium (breadth 0.154 m, length 0.196 m).
  const double cranium =
      superEllipsoid(p - Eigen::Vector3d(0, m_craniumCenterY, -0.085), {0.074, m_craniumRadiusY, 0.098}, 2.2);

  // Jaw and lower face: a rounded box-like section whose half-width follows the jaw contour, from
  // the ears down to the chin, its front a little behind the lips.
  const double y = p.y();
  const double w = std::max(jawHalfWidth(y) * 0.97, 0.012);
  const double front = 0.015 - 0.011 * smoothstep(m_chinY + 0.03, m_chinY, y);
  const double back = -0.085;
  double jaw = superEllipse(p.x(), p.z() - 0.5 * (front + back), w, 0.5 * (front - back), 2.6);
  jaw = smax(jaw, y - (lm(0).y() + 0.03), 0.02);
  jaw = smax(jaw, (m_chinY + 0.002) - y, 0.012);

  // Neck.
  double neck = superEllipse(p.x(), p.z() + 0.080, 0.056, 0.060, 2.0);
  neck = smax(neck, (m_chinY - 0.08) - y, 0.01);
  neck = smax(neck, y - 0.0, 0.01);

  // Ears.
  double ears = 1e9;
  for (double side : {-1.0, 1.0}) {
    ears =
        std::min(ears, superEllipsoid(p - Eigen::Vector3d(side * 0.070, -0.012, -0.088), {0.011, 0.030, 0.017}, 2.0));
  }

  double f = smin(cranium, jaw, 0.025);
  f = smin(f, neck, 0.03);
  f = smin(f, ears, 0.008);
  return f;
}

double HeadShape::relief(double x, double y) const {
  const Eigen::Vector2d p(x, y);
  double h = 0;

  // Nose: ridge from the root (27) to the tip (30), rounded underside to the subnasale (33), alae.
  const Eigen::Vector2d root = lm(27), tip = lm(30), sub = lm(33);
  if (y <= root.y() + 0.02 && y >= sub.y() - 0.01) {
    double amp, width, xr;
    if (y >= tip.y()) {
      const double t = std::clamp((root.y() - y) / (root.y() - tip.y()), 0.0, 1.0);
      amp = 0.003 + 0.018 * std::pow(t, 1.3);
      width = 0.0055 + 0.0035 * t;
      xr = root.x() * (1 - t) + tip.x() * t;
      if (y > root.y()) amp *= gauss((y - root.y()) * (y - root.y()), 0.006);
    } else if (y >= sub.y()) {
      const double t = std::clamp((tip.y() - y) / (tip.y() - sub.y()), 0.0, 1.0);
      amp = 0.008 + 0.013 * std::sqrt(std::max(1.0 - t * t, 0.0));
      width = 0.009 * (1.0 - 0.3 * t);
      xr = tip.x() * (1 - t) + sub.x() * t;
    } else {
      amp = 0.008 * gauss((sub.y() - y) * (sub.y() - y), 0.003);
      width = 0.006;
      xr = sub.x();
    }
    h += amp * std::exp(-((x - xr) / width) * ((x - xr) / width));
  }
  h += 0.004 * gauss((p - tip).squaredNorm(), 0.005);
  for (int i : {31, 35}) {
    const Eigen::Vector2d ala = lm(i) + Eigen::Vector2d((i == 31 ? -1 : 1) * 0.003, 0.003);
    h += 0.009 * gauss((p - ala).squaredNorm(), 0.0055);
  }

  // Eye sockets and eyeballs.
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector2d eye = meanLandmark(m_layout.canonical, side == 0 ? 36 : 42, side == 0 ? 41 : 47);
    h -= 0.009 * gauss((p - (eye + Eigen::Vector2d(0, 0.003))).squaredNorm(), 0.013);
    const double dx = (x - eye.x()) / 0.011, dy = (y - eye.y()) / 0.0065;
    h += 0.0045 * std::exp(-(dx * dx + dy * dy));
  }

  // Brow ridges, a little above the brow landmarks.
  const double browD2 = std::min(polylineDistance2(p, m_layout.canonical, 17, 21, {0, 0.004}),
                                 polylineDistance2(p, m_layout.canonical, 22, 26, {0, 0.004}));
  h += 0.004 * gauss(browD2, 0.006);

  // Cheekbones and the hollow below them.
  for (double side : {-1.0, 1.0}) {
    h += 0.007 * gauss((p - Eigen::Vector2d(side * 0.042, -0.024)).squaredNorm(), 0.015);
    h -= 0.003 * gauss((p - Eigen::Vector2d(side * 0.047, lm(48).y())).squaredNorm(), 0.012);
  }

  // Lips: upper and lower lip masses, the mouth opening between the inner lip lines.
  const double halfMouth = 0.5 * (lm(54).x() - lm(48).x());
  const double mx = (x - 0.5 * (lm(54).x() + lm(48).x())) / (0.95 * halfMouth);
  const double across = std::exp(-std::pow(mx, 4.0));
  const double upperY = 0.5 * (lm(51).y() + lm(62).y());
  const double lowerY = 0.5 * (lm(57).y() + lm(66).y());
  h += 0.0060 * across * gauss((y - upperY) * (y - upperY), 0.0055);
  h += 0.0055 * across * gauss((y - lowerY) * (y - lowerY), 0.0060);
  const double openY = 0.5 * (lm(62).y() + lm(66).y());
  const double openHalf = std::max(0.0015, 0.5 * std::abs(lm(62).y() - lm(66).y()));
  h -= 0.0035 * across * gauss((y - openY) * (y - openY), openHalf);
  // Upper lip above the vermilion bulges towards the nose.
  h += 0.004 * across * gauss((y - 0.5 * (sub.y() + lm(51).y())) * (y - 0.5 * (sub.y() + lm(51).y())), 0.006);

  // Chin and the groove above it.
  h += 0.007 * gauss((p - Eigen::Vector2d(0, m_chinY + 0.014)).squaredNorm(), 0.011);
  const double gy = 0.5 * (lm(57).y() + m_chinY) + 0.004;
  h -= 0.002 * gauss(x * x, 0.012) * gauss((y - gy) * (y - gy), 0.004);
  return h;
}

double HeadShape::value(const Eigen::Vector3d& p) const {
  const double front = smoothstep(-0.05, -0.015, p.z());
  return base(p) - front * relief(p.x(), p.y());
}

}  // namespace skinlaser::assets
