#include "head_layout.hpp"

#include <cmath>

namespace skinlaser::assets {

int mirrorLandmark(int i) {
  if (i <= 16) return 16 - i;  // jaw
  if (i <= 26) return 43 - i;  // brows 17..21 <-> 26..22
  if (i <= 30) return i;       // nose bridge
  if (i <= 35) return 66 - i;  // nostrils 31..35
  static const int eyes[12] = {45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40};
  if (i <= 47) return eyes[i - 36];
  static const int mouth[20] = {54, 53, 52, 51, 50, 49, 48, 59, 58, 57, 56, 55, 64, 63, 62, 61, 60, 67, 66, 65};
  return mouth[i - 48];
}

Eigen::Vector2d meanLandmark(const Landmarks2d& l, int first, int last) {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (int i = first; i <= last; ++i) s += l[i];
  return s / double(last - first + 1);
}

HeadLayout makeHeadLayout(const Landmarks2d& photo, double interEye) {
  const Eigen::Vector2d eyeRight = meanLandmark(photo, 36, 41);  // subject's right eye: image left
  const Eigen::Vector2d eyeLeft = meanLandmark(photo, 42, 47);
  const Eigen::Vector2d mid = 0.5 * (eyeRight + eyeLeft);
  const Eigen::Vector2d d = eyeLeft - eyeRight;
  const double scale = interEye / d.norm();
  const double angle = std::atan2(d.y(), d.x());
  const double c = std::cos(-angle), s = std::sin(-angle);
  Landmarks2d metric;
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector2d q = photo[i] - mid;
    const Eigen::Vector2d r(c * q.x() - s * q.y(), s * q.x() + c * q.y());
    metric[i] = Eigen::Vector2d(r.x(), -r.y()) * scale;  // image y down -> head y up
  }
  HeadLayout layout;
  layout.photo = photo;
  for (int i = 0; i < 68; ++i) {
    const Eigen::Vector2d& a = metric[i];
    const Eigen::Vector2d& b = metric[mirrorLandmark(i)];
    layout.canonical[i] = Eigen::Vector2d(0.5 * (a.x() - b.x()), 0.5 * (a.y() + b.y()));
  }
  return layout;
}

}  // namespace skinlaser::assets
