#include "head_texture.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace skinlaser::assets {

namespace {

double tpsKernel(double r2) {
  return r2 > 1e-20 ? r2 * std::log(r2) : 0.0;
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Eigen::Vector3d samplePortrait(const Image8& img, const Eigen::Vector2d& px) {
  const double u = std::clamp(px.x(), 0.0, img.width - 1.001), v = std::clamp(px.y(), 0.0, img.height - 1.001);
  const int x0 = int(u), y0 = int(v);
  const double fx = u - x0, fy = v - y0;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const double a = img.at(x0, y0)[c] * (1 - fx) + img.at(x0 + 1, y0)[c] * fx;
    const double b = img.at(x0, y0 + 1)[c] * (1 - fx) + img.at(x0 + 1, y0 + 1)[c] * fx;
    out[c] = a * (1 - fy) + b * fy;
  }
  return out;
}

/// Signed distance to a closed polygon: negative inside.
double polygonSignedDistance(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = 1e9;
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[j];
    const Eigen::Vector2d& b = poly[i];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * ab)).norm());
    if ((b.y() > p.y()) != (a.y() > p.y()) && p.x() < (a.x() - b.x()) * (p.y() - b.y()) / (a.y() - b.y()) + b.x())
      inside = !inside;
  }
  return inside ? -best : best;
}

/// Smooth deterministic noise in [-1, 1] (value noise on a lattice of the given cell size).
double valueNoise(const Eigen::Vector3d& p, double cell) {
  auto hash = [](int x, int y, int z) {
    std::uint32_t h = std::uint32_t(x) * 73856093u ^ std::uint32_t(y) * 19349663u ^ std::uint32_t(z) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return (h & 0xffff) / 32767.5 - 1.0;
  };
  const Eigen::Vector3d q = p / cell;
  const int x = int(std::floor(q.x())), y = int(std::floor(q.y())), z = int(std::floor(q.z()));
  const double fx = q.x() - x, fy = q.y() - y, fz = q.z() - z;
  double acc = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        acc += hash(x + dx, y + dy, z + dz) * (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
  return acc;
}

Eigen::Vector3d meanColour(const Image8& img, const LandmarkWarp& warp, const std::vector<Eigen::Vector2d>& at) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& q : at) {
    for (double dx = -0.006; dx <= 0.006; dx += 0.003) {
      for (double dy = -0.006; dy <= 0.006; dy += 0.003) {
        s += samplePortrait(img, warp(q + Eigen::Vector2d(dx, dy)));
        ++n;
      }
    }
  }
  return s / n;
}

}  // namespace

LandmarkWarp::LandmarkWarp(const HeadLayout& layout) {
  m_src.assign(layout.canonical.begin(), layout.canonical.end());
  const int n = int(m_src.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n + 3, n + 3);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n + 3, 2);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = tpsKernel((m_src[i] - m_src[j]).squaredNorm());
    A(i, i) += 1e-9;  // light regularisation
    A(i, n) = 1;
    A(i, n + 1) = m_src[i].x();
    A(i, n + 2) = m_src[i].y();
    A(n, i) = 1;
    A(n + 1, i) = m_src[i].x();
    A(n + 2, i) = m_src[i].y();
    b.row(i) = layout.photo[i].transpose();
  }
  m_weights = A.fullPivLu().solve(b);
}

Eigen::Vector2d LandmarkWarp::operator()(const Eigen::Vector2d& q) const {
  const int n = int(m_src.size());
  Eigen::Vector2d out = m_weights.row(n).transpose() + m_weights.row(n + 1).transpose() * q.x() +
                        m_weights.row(n + 2).transpose() * q.y();
  for (int i = 0; i < n; ++i) out += m_weights.row(i).transpose() * tpsKernel((q - m_src[i]).squaredNorm());
  return out;
}

Image8 bakeHeadTexture(const HeadShape& shape, const RadialGrid& grid, const Image8& portrait,
                       const HeadTextureParams& params) {
  const LandmarkWarp warp(shape.layout());
  const auto& lm = shape.layout().canonical;
  double browTop = -1;
  for (int i = 17; i <= 26; ++i) browTop = std::max(browTop, lm[i].y());

  // Face outline: the jaw contour, closed over the forehead up to the hairline.
  std::vector<Eigen::Vector2d> outline(lm.begin(), lm.begin() + 17);
  const double w = std::abs(lm[16].x());
  for (double a : {0.15, 0.35, 0.55, 0.75, 1.0, 1.25, 1.45, 1.65, 1.85}) {
    const double ang = a * M_PI / 2;  // from the right temple over the top to the left temple
    outline.emplace_back(w * 0.97 * std::cos(ang), lm[16].y() + (browTop + 0.05 - lm[16].y()) * std::sin(ang));
  }

  const Eigen::Vector3d skin = meanColour(portrait, warp, {{-0.040, -0.030}, {0.040, -0.030}, {0.0, browTop + 0.02}});
  const Eigen::Vector3d hair = meanColour(portrait, warp, {{-0.035, browTop + 0.065}, {0.035, browTop + 0.065}});

  Image8 tex(params.width, params.height, 3);
#pragma omp parallel for schedule(dynamic, 8)
  for (int j = 0; j < params.height; ++j) {
    for (int i = 0; i < params.width; ++i) {
      const double lon = -M_PI + 2.0 * M_PI * (i + 0.5) / params.width;
      const double lat = M_PI / 2 - M_PI * (j + 0.5) / params.height;
      const Eigen::Vector3d p = grid.center + grid.radiusAt(lon, lat) * directionOf(lon, lat);

      // Hair above a line that runs from the temples down to the nape; skin elsewhere.
      const double back = smoothstep(-0.04, -0.13, p.z());
      const double hairLine = (browTop + 0.035) * (1 - back) + (-0.050) * back;
      const double hairW = smoothstep(-0.008, 0.008, p.y() - hairLine + 0.006 * valueNoise(p, 0.01));
      Eigen::Vector3d colour = skin * (1 - hairW) + hair * hairW;
      colour *= 1.0 + 0.05 * valueNoise(p, 0.004) + 0.04 * valueNoise(p, 0.0015);

      double faceW = 0;
      if (p.z() > -0.07) {
        const double d = polygonSignedDistance(outline, p.head<2>());
        faceW = 1.0 - smoothstep(-params.feather, 0.0, d);
        if (faceW > 0) {
          const double e = 1e-4;
          const Eigen::Vector3d g(
              (shape.value(p + Eigen::Vector3d(e, 0, 0)) - shape.value(p - Eigen::Vector3d(e, 0, 0))),
              (shape.value(p + Eigen::Vector3d(0, e, 0)) - shape.value(p - Eigen::Vector3d(0, e, 0))),
              (shape.value(p + Eigen::Vector3d(0, 0, e)) - shape.value(p - Eigen::Vector3d(0, 0, e))));
          faceW *= smoothstep(0.05, 0.3, g.normalized().z());
        }
      }
      if (faceW > 0) colour = colour * (1 - faceW) + samplePortrait(portrait, warp(p.head<2>())) * faceW;
      std::uint8_t* out = tex.at(i, j);
      for (int c = 0; c < 3; ++c) out[c] = std::uint8_t(std::clamp(colour[c] + 0.5, 0.0, 255.0));
    }
  }
  return tex;
}

}  // namespace skinlaser::assets
