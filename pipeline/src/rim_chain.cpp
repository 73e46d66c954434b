#include "rim_chain.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "spacing_grid.hpp"

namespace skinlaser::detail {

namespace {

LatticeSite siteAt(const RegionFrame& frame, const RegionRaster& raster, double s, double t) {
  return {s, t, frame.toWorld(s, t, raster.height(s, t))};
}

/// The sites of one walk around a closed contour from index `start`, kept clear of `kept` (and of each
/// other).
std::vector<LatticeSite> walk(const RegionFrame& frame, const RegionRaster& raster,
                              const std::vector<LatticeSite>& contour, std::size_t start, const SpacingGrid& kept,
                              const std::function<bool(const LatticeSite&)>& accept, double step) {
  std::vector<LatticeSite> out;
  auto clear = [&](const LatticeSite& q) {
    const double d2 = step * step;
    auto far = [&](const LatticeSite& k) { return (k.x - q.x).squaredNorm() >= d2; };
    return !kept.anyWithin(q.x, step) && std::all_of(out.begin(), out.end(), far);
  };
  auto take = [&](const LatticeSite& site) {
    if (!clear(site) || !accept(site)) return false;
    out.push_back(site);
    return true;
  };
  const std::size_t n = contour.size();
  bool placed = take(contour[start % n]);
  for (std::size_t k = 1; k <= n; ++k) {
    const LatticeSite& a = contour[(start + k - 1) % n];
    const LatticeSite& b = contour[(start + k) % n];
    if (!placed) {
      placed = take(b);
      continue;
    }
    const Eigen::Vector3d& last = out.back().x;
    if ((b.x - last).norm() < step) continue;
    if ((a.x - last).norm() >= step) {  // the last site was placed past a (after a rejection)
      take(b);
      continue;
    }
    // Where along a -> b the distance from the last site reaches one step.
    double lo = 0, hi = 1;
    for (int it = 0; it < 24; ++it) {
      const double u = 0.5 * (lo + hi);
      const LatticeSite q = siteAt(frame, raster, a.s + u * (b.s - a.s), a.t + u * (b.t - a.t));
      ((q.x - last).norm() < step ? lo : hi) = u;
    }
    const LatticeSite q = siteAt(frame, raster, a.s + hi * (b.s - a.s), a.t + hi * (b.t - a.t));
    if (!take(q)) take(b);
  }
  return out;
}

}  // namespace

std::vector<std::vector<LatticeSite>> rimChain(const RegionFrame& frame, const RegionRaster& raster,
                                               const std::vector<std::uint8_t>& fits,
                                               const std::function<bool(const LatticeSite&)>& accept,
                                               const RimChainParams& params) {
  std::vector<std::vector<LatticeSite>> chains;
  if (raster.cols() < 3 || raster.rows() < 3 || fits.size() != raster.cellCount()) return chains;
  const double step = params.step;
  SpacingGrid kept(step);
  auto keep = [&](std::vector<LatticeSite> chain) {
    for (const LatticeSite& s : chain) kept.insert(s.x);
    chains.push_back(std::move(chain));
  };
  cv::Mat mask(raster.rows(), raster.cols(), CV_8U);
  for (std::size_t k = 0; k < fits.size(); ++k) mask.data[k] = fits[k] ? 255 : 0;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::stable_sort(contours.begin(), contours.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  for (const std::vector<cv::Point>& c : contours) {
    if (c.size() < 3) continue;
    std::vector<LatticeSite> contour;
    contour.reserve(c.size());
    for (const cv::Point& p : c) {
      const std::size_t k =
          static_cast<std::size_t>(p.y) * static_cast<std::size_t>(raster.cols()) + static_cast<std::size_t>(p.x);
      contour.push_back(siteAt(frame, raster, raster.cellS(k), raster.cellT(k)));
    }
    std::vector<LatticeSite> best;
    const int starts = std::max(1, params.starts);
    for (int k = 0; k < starts; ++k) {
      const std::size_t start = c.size() * static_cast<std::size_t>(k) / static_cast<std::size_t>(starts);
      std::vector<LatticeSite> w = walk(frame, raster, contour, start, kept, accept, step);
      if (w.size() > best.size()) best = std::move(w);
    }
    if (!best.empty()) keep(std::move(best));
  }
  return chains;
}

}  // namespace skinlaser::detail
