#include "pipeline/reconstruction.hpp"

#include <string>

namespace skinlaser {

namespace {

Cloud transformed(const Cloud& in, const Pose& T) {
  Cloud out = in;
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (SurfacePoint& p : out.points) {
    p.x = R * p.x + t;
    p.n = R * p.n;
  }
  return out;
}

}  // namespace

Expected<Reconstruction> reconstructFace(std::span<const ViewCloud> views, const ReconstructionParams& params) {
  if (views.empty()) return makeError(ErrorCode::InvalidArgument, "reconstruction: no view");
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!views[i].cloud.hasColors || countFinite(views[i].cloud) == 0 || !views[i].camera.allFinite()) {
      return makeError(ErrorCode::InvalidArgument,
                       "reconstruction: view " + std::to_string(i) + " has no colours, no finite point or no camera");
    }
  }
  // The frontal view's 2 mm grid with normals: the target of every registration.
  const std::vector<Eigen::Vector3d> frontalCamera{views[0].camera};
  auto frontalGrid = voxelDownsample(views[0].cloud, params.voxel);
  if (!frontalGrid) return tl::unexpected(frontalGrid.error());
  auto target = estimateNormals(*frontalGrid, frontalCamera, params.normals);
  if (!target) return tl::unexpected(target.error());

  Reconstruction out;
  out.views.resize(views.size());
  Cloud fused, support;
  fused.hasColors = support.hasColors = true;
  for (std::size_t i = 0; i < views.size(); ++i) {
    ViewRegistration& reg = out.views[i];
    auto viewGrid = i == 0 ? frontalGrid : voxelDownsample(views[i].cloud, params.voxel);
    if (!viewGrid) return tl::unexpected(viewGrid.error());
    if (i > 0) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      std::size_t count = 0;
      for (const SurfacePoint& p : views[i].cloud.points) {
        if (!p.x.allFinite()) continue;
        centre += p.x.cast<double>();
        ++count;
      }
      centre /= double(count);
      // A stage's result becomes the correction if it ran and stays within the guard; otherwise the
      // previous one is kept and the reason recorded.
      auto accept = [&](const Expected<RegistrationResult>& r, RegistrationResult& stored, const char* keeping,
                        const char* stage) {
        if (!r) {
          reg.kept = std::string(keeping) + ": " + r.error().message;
          return false;
        }
        stored = *r;
        if (auto ok = checkRegistration(*r, Pose::Identity(), centre, params.guard); !ok) {
          reg.kept = std::string(keeping) + ": " + stage + " " + ok.error().message;
          return false;
        }
        reg.correction = r->T;
        return true;
      };
      if (accept(pointToPlaneIcp(*viewGrid, *target, Pose::Identity(), params.icp), reg.geometric, "robot pose kept",
                 "point-to-plane")) {
        accept(coloredIcp(views[i].cloud, views[0].cloud, reg.correction, params.colored), reg.colored,
               "point-to-plane result kept", "colored");
      }
    }
    // Normals per view, facing the camera that saw the surface (a camera on the other side of the head
    // would flip them), then carried with the points.
    const std::vector<Eigen::Vector3d> camera{views[i].camera};
    auto withNormals = estimateNormals(*viewGrid, camera, params.normals);
    if (!withNormals) return tl::unexpected(withNormals.error());
    const Cloud moved = transformed(*withNormals, reg.correction);
    fused.points.insert(fused.points.end(), moved.points.begin(), moved.points.end());
    const Cloud movedRaw = transformed(views[i].cloud, reg.correction);
    for (const SurfacePoint& p : movedRaw.points) {
      if (p.x.allFinite()) support.points.push_back(p);
    }
  }
  fused.width = static_cast<std::uint32_t>(fused.points.size());
  fused.hasNormals = true;
  support.width = static_cast<std::uint32_t>(support.points.size());
  // One point per 2 mm voxel (positions, normals and colours of the views averaged), then onto the plane
  // of every view's points around it.
  auto grid = voxelDownsample(fused, params.voxel);
  if (!grid) return tl::unexpected(grid.error());
  auto smooth = projectToLocalPlanes(*grid, support, params.planeRadius);
  if (!smooth) return tl::unexpected(smooth.error());
  auto clean = removeOutliers(*smooth, params.outliers);
  if (!clean) return tl::unexpected(clean.error());
  if (clean->empty()) return makeError(ErrorCode::Degenerate, "reconstruction: nothing left after the clean-up");
  out.cloud = std::move(*clean);
  return out;
}

}  // namespace skinlaser
