#include "pipeline/scan_reconstruction.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace skinlaser {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Where the frontal crop's points fall in another view: the box of their projections (2nd to 98th
/// percentile, so that a few stray points do not widen it), clipped to the image.
Expected<PixelRect> projectedCrop(const Cloud& frontal, const CapturedView& view) {
  const Pose T_C_B = view.T_B_C.inverse();
  std::vector<double> us, vs;
  for (const SurfacePoint& p : frontal.points) {
    if (!p.x.allFinite()) continue;
    const Eigen::Vector3d x = T_C_B * p.x.cast<double>();
    if (!(x.z() > 0)) continue;
    const Eigen::Vector2d uv = view.K.project(x);
    us.push_back(uv.x() - 0.5);
    vs.push_back(uv.y() - 0.5);
  }
  if (us.size() < 100) return makeError(ErrorCode::NotFound, "the frontal face is not in front of this camera");
  auto quantile = [](std::vector<double>& a, double q) {
    const std::size_t k = std::min(a.size() - 1, static_cast<std::size_t>(q * double(a.size())));
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
    return a[k];
  };
  PixelRect r{static_cast<int>(std::floor(quantile(us, 0.02))), static_cast<int>(std::floor(quantile(vs, 0.02))),
              static_cast<int>(std::ceil(quantile(us, 0.98))), static_cast<int>(std::ceil(quantile(vs, 0.98)))};
  r.left = std::max(r.left, 0);
  r.top = std::max(r.top, 0);
  r.right = std::min(r.right, view.K.width - 1);
  r.bottom = std::min(r.bottom, view.K.height - 1);
  if (r.empty()) return makeError(ErrorCode::NotFound, "the frontal face falls off this view's image");
  return r;
}

}  // namespace

Expected<std::vector<ViewCloud>> cropViews(std::span<const CapturedView> views, const FaceLandmarker& landmarker,
                                           const ScanReconstructionParams& params, std::vector<ViewCrop>& crops,
                                           FaceDetection& frontalFace) {
  crops.clear();
  if (views.empty()) return makeError(ErrorCode::InvalidArgument, "scan: no view was captured");
  std::vector<ViewCloud> clouds;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const CapturedView& view = views[i];
    const std::string name = "view " + std::to_string(i + 1) + (i == 0 ? " (frontal)" : "");
    ViewCrop crop;
    auto face = landmarker.detectPrimary(view.color);
    if (face) {
      crop.faceDetected = true;
      crop.facesFound = face->facesFound;
      if (face->facesFound > 1)
        crop.note = std::to_string(face->facesFound) + " faces found; the one nearest the image centre was taken";
      auto rect = faceCrop(face->face.box, view.K.width, view.K.height, params.margins);
      if (!rect) return makeError(rect.error().code, name + ": " + rect.error().message);
      crop.crop = *rect;
      if (i == 0) frontalFace = face->face;
    } else if (i == 0) {
      return makeError(face.error().code, name + ": " + face.error().message);
    } else {
      auto rect = projectedCrop(clouds.front().cloud, view);
      if (!rect) return makeError(rect.error().code, name + ": no face detected and " + rect.error().message);
      crop.crop = *rect;
      crop.note = "no face detected; cropped where the frontal face falls in this view";
    }
    auto cloud = rgbdToCloud(view.color, view.depth, view.K, view.T_B_C, crop.crop, params.cloud);
    if (!cloud) return makeError(cloud.error().code, name + ": " + cloud.error().message);
    crop.points = countFinite(*cloud);
    crops.push_back(crop);
    clouds.push_back({std::move(*cloud), view.T_B_C.translation()});
  }
  return clouds;
}

Expected<ScanReconstruction> reconstructScan(std::span<const CapturedView> views, const FaceLandmarker& landmarker,
                                             const ScanReconstructionParams& params) {
  ScanReconstruction result;
  auto start = std::chrono::steady_clock::now();
  auto clouds = cropViews(views, landmarker, params, result.crops, result.frontalFace);
  if (!clouds) return tl::unexpected(clouds.error());
  result.cropSeconds = secondsSince(start);
  start = std::chrono::steady_clock::now();
  auto fused = reconstructFace(*clouds, params.reconstruction);
  if (!fused) return makeError(fused.error().code, "reconstruction: " + fused.error().message);
  result.registerSeconds = secondsSince(start);
  result.fused = std::move(*fused);
  return result;
}

std::string describeView(const ScanReconstruction& scan, std::size_t i) {
  const ViewCrop& crop = scan.crops.at(i);
  const ViewRegistration& reg = scan.fused.views.at(i);
  char line[256];
  std::snprintf(line, sizeof line, "view %zu: %zu points%s, registration moved it %.2f mm / %.3f deg", i + 1,
                crop.points, crop.faceDetected ? "" : " (no face detected: frontal crop projected)",
                reg.correction.translation().norm() * 1e3,
                Eigen::AngleAxisd(reg.correction.linear()).angle() * 180.0 / 3.14159265358979323846);
  return std::string(line) + (reg.kept.empty() ? "" : "; kept: " + reg.kept);
}

}  // namespace skinlaser
