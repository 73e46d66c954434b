#include "pipeline/rgbd_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skinlaser {

namespace {

std::string rectText(const PixelRect& r) {
  return "[" + std::to_string(r.left) + ", " + std::to_string(r.top) + "] - [" + std::to_string(r.right) + ", " +
         std::to_string(r.bottom) + "]";
}

PixelRect clip(PixelRect r, int width, int height) {
  r.left = std::max(r.left, 0);
  r.top = std::max(r.top, 0);
  r.right = std::min(r.right, width - 1);
  r.bottom = std::min(r.bottom, height - 1);
  return r;
}

}  // namespace

Expected<PixelRect> faceCrop(const FaceBox& box, int width, int height, const FaceCropMargins& margins) {
  const bool marginsOk = std::isfinite(margins.sides) && std::isfinite(margins.top) && std::isfinite(margins.bottom) &&
                         margins.sides >= 0 && margins.top >= 0 && margins.bottom >= 0;
  if (!std::isfinite(box.left) || !std::isfinite(box.top) || !std::isfinite(box.right) || !std::isfinite(box.bottom) ||
      !marginsOk || box.right < box.left || box.bottom < box.top) {
    return makeError(ErrorCode::InvalidArgument, "face crop: the face box or the margins are not valid");
  }
  const double w = box.width() + 1, h = box.height() + 1;
  PixelRect r{static_cast<int>(std::floor(box.left - margins.sides * w)),
              static_cast<int>(std::floor(box.top - margins.top * h)),
              static_cast<int>(std::ceil(box.right + margins.sides * w)),
              static_cast<int>(std::ceil(box.bottom + margins.bottom * h))};
  r = clip(r, width, height);
  if (r.empty()) return makeError(ErrorCode::NotFound, "face crop: the face box lies off the image");
  return r;
}

Expected<Cloud> rgbdToCloud(const Image8& color, const Image16& depth, const CameraIntrinsics& K, const Pose& T_B_C,
                            const PixelRect& crop, const RgbdCloudParams& params) {
  if (!K.valid() || color.width != K.width || color.height != K.height || depth.width != K.width ||
      depth.height != K.height || color.channels < 3 || depth.data.size() != std::size_t(K.width) * K.height) {
    return makeError(ErrorCode::InvalidArgument,
                     "RGB-D to cloud: colour " + std::to_string(color.width) + "x" + std::to_string(color.height) +
                         ", depth " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         " and intrinsics " + std::to_string(K.width) + "x" + std::to_string(K.height) + " must agree");
  }
  const PixelRect r = clip(crop, K.width, K.height);
  if (r.empty()) return makeError(ErrorCode::InvalidArgument, "RGB-D to cloud: empty crop " + rectText(crop));
  Cloud cloud;
  cloud.width = static_cast<std::uint32_t>(r.width());
  cloud.height = static_cast<std::uint32_t>(r.height());
  cloud.hasColors = true;
  cloud.points.resize(std::size_t(cloud.width) * cloud.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t valid = 0;
  for (int v = r.top; v <= r.bottom; ++v) {
    for (int u = r.left; u <= r.right; ++u) {
      SurfacePoint& p = cloud.points[std::size_t(v - r.top) * cloud.width + std::size_t(u - r.left)];
      const double z = depth.at(u, v) * 1e-3;
      const std::uint8_t* c = color.at(u, v);
      p.c = {c[0], c[1], c[2]};
      if (!(z > 0) || z < params.minDepth || z > params.maxDepth) {
        p.x = Eigen::Vector3f(nan, nan, nan);
        continue;
      }
      // Pixel (u, v) covers [u, u + 1) x [v, v + 1) in K's coordinates: its centre is at u + 0.5.
      p.x = (T_B_C * K.backProject(u + 0.5, v + 0.5, z)).cast<float>();
      ++valid;
    }
  }
  if (valid == 0) {
    return makeError(ErrorCode::NotFound, "RGB-D to cloud: no valid depth in the face crop " + rectText(r) +
                                              " (the face is nearer than " + std::to_string(params.minDepth) +
                                              " m or farther than " + std::to_string(params.maxDepth) + " m)");
  }
  return cloud;
}

Expected<Cloud> cropOrganized(const Cloud& cloud, const PixelRect& crop) {
  if (!cloud.isOrganized()) return makeError(ErrorCode::InvalidArgument, "crop: the cloud is not organized");
  const PixelRect r = clip(crop, static_cast<int>(cloud.width), static_cast<int>(cloud.height));
  if (r.empty()) return makeError(ErrorCode::InvalidArgument, "crop: empty crop " + rectText(crop));
  Cloud out;
  out.width = static_cast<std::uint32_t>(r.width());
  out.height = static_cast<std::uint32_t>(r.height());
  out.hasColors = cloud.hasColors;
  out.hasNormals = cloud.hasNormals;
  out.points.reserve(std::size_t(out.width) * out.height);
  for (int v = r.top; v <= r.bottom; ++v) {
    for (int u = r.left; u <= r.right; ++u) out.points.push_back(cloud.points[std::size_t(v) * cloud.width + u]);
  }
  if (!cloud.labels.empty()) {
    for (int v = r.top; v <= r.bottom; ++v) {
      for (int u = r.left; u <= r.right; ++u) out.labels.push_back(cloud.labels[std::size_t(v) * cloud.width + u]);
    }
  }
  return out;
}

}  // namespace skinlaser
