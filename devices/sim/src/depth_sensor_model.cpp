#include "sim/depth_sensor_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>

namespace skinlaser::sim {

namespace {

constexpr int kTableBits = 16;
constexpr std::size_t kTableSize = std::size_t(1) << kTableBits;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t hashPixel(std::uint64_t seed, std::uint64_t index) {
  return splitmix64(splitmix64(seed) ^ index);
}

/// Normal quantiles at (i + 0.5) / kTableSize (Newton on the normal CDF written with erfc).
const std::vector<float>& normalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kTableSize);
    for (std::size_t i = 0; i < kTableSize / 2; ++i) {
      const double p = (double(i) + 0.5) / double(kTableSize);  // lower half; the upper one is symmetric
      double x = -1.0;
      for (int it = 0; it < 60; ++it) {
        const double cdf = 0.5 * std::erfc(-x / std::numbers::sqrt2);
        const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
        const double step = (cdf - p) / pdf;
        x -= std::clamp(step, -1.0, 1.0);
        if (std::abs(step) < 1e-12) break;
      }
      t[i] = float(x);
      t[kTableSize - 1 - i] = float(-x);
    }
    return t;
  }();
  return table;
}

bool hit(float z) {
  return std::isfinite(z) && z > 0.0f;
}

/// Whether the angle between the surface normal n and the view ray exceeds acos(cosMax), i.e.
/// |n . ray| < cosMax |n| |ray| (or n or ray is zero). Decided on squares, without square roots, unless
/// the two sides are within a relative 1e-9 of each other.
bool grazing(const Eigen::Vector3d& n, const Eigen::Vector3d& ray, double cosMax) {
  const double d = n.dot(ray), n2 = n.squaredNorm(), r2 = ray.squaredNorm();
  if (cosMax > 0.0 && n2 > 1e-150 && n2 < 1e150 && r2 > 1e-150 && r2 < 1e150 && std::abs(d) < 1e150) {
    const double lhs = d * d, rhs = cosMax * cosMax * n2 * r2;
    if (lhs > rhs * (1.0 + 1e-9)) return false;
    if (lhs < rhs * (1.0 - 1e-9)) return true;
  }
  const double nn = std::sqrt(n2) * std::sqrt(r2);
  return !(nn > 0) || std::abs(d) < cosMax * nn;
}

/// Normal noise in whole grey levels for each table entry: floor(sigma * table[k] + 0.5), so that
/// level + offset is lround(level + noise); clamped to +-256, beyond which every level saturates.
/// The table of the last sigma is kept.
std::shared_ptr<const std::vector<std::int16_t>> colorOffsets(double sigma) {
  static std::mutex mutex;
  static double cachedSigma = 0.0;
  static std::shared_ptr<const std::vector<std::int16_t>> cached;
  std::lock_guard lock(mutex);
  if (!cached || cachedSigma != sigma) {
    const std::vector<float>& table = normalTable();
    auto offsets = std::make_shared<std::vector<std::int16_t>>(table.size());
    for (std::size_t k = 0; k < table.size(); ++k)
      (*offsets)[k] = std::int16_t(std::clamp(std::floor(sigma * table[k] + 0.5), -256.0, 256.0));
    cached = std::move(offsets);
    cachedSigma = sigma;
  }
  return cached;
}

}  // namespace

double normalSample(std::uint64_t seed, std::uint64_t index) {
  return normalTable()[hashPixel(seed, index) & (kTableSize - 1)];
}

Image16 applyDepthSensorModel(const std::vector<float>& depth, const CameraIntrinsics& K,
                              const DepthSensorParams& params, std::uint64_t seed) {
  const int W = K.width, H = K.height;
  Image16 out(W, H);
  if (W <= 0 || H <= 0 || depth.size() != std::size_t(W) * H) return out;
  const std::vector<float>& table = normalTable();
  const double cosMax = std::cos(params.maxIncidenceAngle);
  const int r = std::max(0, params.edgeRadius);
  const float jump = float(params.edgeJump);
  const float inf = std::numeric_limits<float>::infinity();
  const std::uint64_t pixelSeed = splitmix64(seed);
  // Back-projection K^-1 (u, v, 1) z of pixel centres, per column and per row.
  std::vector<double> rayX(static_cast<std::size_t>(W)), rayY(static_cast<std::size_t>(H));
  for (int x = 0; x < W; ++x) rayX[std::size_t(x)] = (x + 0.5 - K.cx) / K.fx;
  for (int y = 0; y < H; ++y) rayY[std::size_t(y)] = (y + 0.5 - K.cy) / K.fy;
  auto z = [&](int x, int y) { return depth[std::size_t(y) * W + x]; };
  auto point = [&](int x, int y) {
    const double d = double(z(x, y));
    return Eigen::Vector3d(rayX[std::size_t(x)] * d, rayY[std::size_t(y)] * d, d);
  };

  // Columns of the first and last hit of each row (none: first > last); only those spans need work.
  std::vector<int> first(static_cast<std::size_t>(H), W), last(static_cast<std::size_t>(H), -1);
  for (int y = 0; y < H; ++y) {
    const float* row = depth.data() + std::size_t(y) * W;
    int a = 0, b = W - 1;
    while (a < W && !hit(row[a])) ++a;
    while (b >= a && !hit(row[b])) --b;
    first[std::size_t(y)] = a;
    last[std::size_t(y)] = b;
  }

  // 1. Edges: a background or jumping neighbour within r, i.e. the (2r+1)^2 window's extremes
  // (background counts as -inf for the minimum, +inf for the maximum). The window's horizontal
  // extremes of rows y - r .. y + r are kept in a ring, over the spans of the rows within r.
  const int ringRows = 2 * r + 1;
  std::vector<float> ringLo(std::size_t(ringRows) * W), ringHi(std::size_t(ringRows) * W);
  std::vector<float> windowLo(static_cast<std::size_t>(W)), windowHi(static_cast<std::size_t>(W));
  const auto horizontal = [&](int yy) {
    int a = W, b = -1;
    for (int y = std::max(yy - r, 0); y <= std::min(yy + r, H - 1); ++y) {
      a = std::min(a, first[std::size_t(y)]);
      b = std::max(b, last[std::size_t(y)]);
    }
    const float* row = depth.data() + std::size_t(yy) * W;
    float* lo = ringLo.data() + std::size_t(yy % ringRows) * W;
    float* hi = ringHi.data() + std::size_t(yy % ringRows) * W;
    for (int x = a; x <= b; ++x) {
      float mn = inf, mx = -inf;
      for (int xx = std::max(x - r, 0); xx <= std::min(x + r, W - 1); ++xx) {
        const bool h = hit(row[xx]);
        mn = std::min(mn, h ? row[xx] : -inf);
        mx = std::max(mx, h ? row[xx] : inf);
      }
      lo[x] = mn;
      hi[x] = mx;
    }
  };
  for (int yy = 0; yy < std::min(r, H); ++yy) horizontal(yy);

  for (int y = 0; y < H; ++y) {
    if (y + r < H) horizontal(y + r);
    const int a = first[std::size_t(y)], b = last[std::size_t(y)];
    if (a > b) continue;
    std::fill(windowLo.begin() + a, windowLo.begin() + b + 1, inf);
    std::fill(windowHi.begin() + a, windowHi.begin() + b + 1, -inf);
    for (int yy = std::max(y - r, 0); yy <= std::min(y + r, H - 1); ++yy) {
      const float* lo = ringLo.data() + std::size_t(yy % ringRows) * W;
      const float* hi = ringHi.data() + std::size_t(yy % ringRows) * W;
      for (int x = a; x <= b; ++x) {
        windowLo[std::size_t(x)] = std::min(windowLo[std::size_t(x)], lo[x]);
        windowHi[std::size_t(x)] = std::max(windowHi[std::size_t(x)], hi[x]);
      }
    }
    for (int x = a; x <= b; ++x) {
      const float zc = z(x, y);
      if (!hit(zc)) continue;
      const float mn = windowLo[std::size_t(x)], mx = windowHi[std::size_t(x)];
      if (mx == inf || mx - zc > jump || zc - mn > jump) continue;
      // 2. Grazing angle: normal from central (or, at the border, one-sided) differences.
      const int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, W - 1);
      const int y0 = std::max(y - 1, 0), y1 = std::min(y + 1, H - 1);
      if (x0 == x1 || y0 == y1 || !hit(z(x0, y)) || !hit(z(x1, y)) || !hit(z(x, y0)) || !hit(z(x, y1))) continue;
      const Eigen::Vector3d du = point(x1, y) - point(x0, y);
      const Eigen::Vector3d dv = point(x, y1) - point(x, y0);
      if (grazing(du.cross(dv), point(x, y), cosMax)) continue;
      // 3. Noise and 4. quantisation and range.
      const std::size_t index = std::size_t(y) * W + x;
      const double sigma = params.noiseK * double(zc) * double(zc);
      const double noisy = double(zc) + sigma * table[splitmix64(pixelSeed ^ index) & (kTableSize - 1)];
      const double mm = std::round(noisy * 1000.0);
      if (mm < params.minDepth * 1000.0 || mm > params.maxDepth * 1000.0 || mm > 65535.0) continue;
      out.data[index] = std::uint16_t(mm);
    }
  }
  return out;
}

void addColorNoise(Image8& image, double sigma, std::uint64_t seed) {
  if (!(sigma > 0) || image.width <= 0 || image.height <= 0) return;
  const auto table = colorOffsets(sigma);
  const std::vector<std::int16_t>& offsets = *table;
  const std::size_t width = std::size_t(image.width);
  const int channels = image.channels, noisy = std::min(channels, 4);
  if (image.data.size() < width * image.height * std::size_t(std::max(channels, 0))) return;
  const std::uint64_t pixelSeed = splitmix64(splitmix64(seed ^ 0xC0102ull));
  for (std::size_t i = 0, end = width * image.height; i < end; ++i) {
    std::uint64_t h = splitmix64(pixelSeed ^ i);
    std::uint8_t* v = image.data.data() + i * channels;
    for (int c = 0; c < noisy; ++c, h >>= kTableBits)
      v[c] = std::uint8_t(std::clamp(int(v[c]) + offsets[h & (kTableSize - 1)], 0, 255));
  }
}

}  // namespace skinlaser::sim
