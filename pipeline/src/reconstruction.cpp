#include "pipeline/reconstruction.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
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

/// The mean of the finite points (the view's centre, where the guard judges a correction's movement).
Eigen::Vector3d centroidOf(const Cloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t count = 0;
  for (const SurfacePoint& p : cloud.points) {
    if (!p.x.allFinite()) continue;
    sum += p.x.cast<double>();
    ++count;
  }
  return count ? Eigen::Vector3d(sum / static_cast<double>(count)) : sum;
}

void append(Cloud& to, const Cloud& from) {
  to.points.insert(to.points.end(), from.points.begin(), from.points.end());
  to.width = static_cast<std::uint32_t>(to.points.size());
  to.height = 1;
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
  // Each view's 2 mm grid, with normals facing the camera that saw the surface (a camera on the other side
  // of the head would flip them).
  std::vector<Cloud> grids(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    auto grid = voxelDownsample(views[i].cloud, params.voxel);
    if (!grid) return tl::unexpected(grid.error());
    const std::vector<Eigen::Vector3d> camera{views[i].camera};
    auto withNormals = estimateNormals(*grid, camera, params.normals);
    if (!withNormals) return tl::unexpected(withNormals.error());
    grids[i] = std::move(*withNormals);
  }

  Reconstruction out;
  out.views.resize(views.size());
  // The model each view registers to: the frontal view and the views registered before it that are nearer
  // to it than the frontal one is. The views are taken nearest the frontal one first (by the angle their
  // cameras make at the frontal cloud's centre), so a view far round the head meets the surface its
  // neighbour on the way to the front added, not only the frontal view's edge.
  const Eigen::Vector3d frontalCentre = centroidOf(views[0].cloud);
  auto angleBetween = [&](std::size_t i, std::size_t j) {
    const Eigen::Vector3d a = views[i].camera - frontalCentre, b = views[j].camera - frontalCentre;
    return std::atan2(a.cross(b).norm(), a.dot(b));
  };
  std::vector<std::size_t> order(views.size() - 1);
  std::iota(order.begin(), order.end(), std::size_t{1});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return angleBetween(0, a) < angleBetween(0, b); });
  // Each view's grid and cloud carried by its correction, once it is registered (the frontal view's: as is).
  std::vector<Cloud> movedGrids(views.size()), movedClouds(views.size());
  movedGrids[0] = grids[0];
  movedClouds[0] = views[0].cloud;
  std::vector<std::size_t> registered{0};
  for (std::size_t i : order) {
    Cloud model, modelColours;
    for (std::size_t j : registered) {
      if (j != 0 && angleBetween(i, j) >= angleBetween(i, 0)) continue;
      append(model, movedGrids[j]);
      append(modelColours, movedClouds[j]);
    }
    model.hasNormals = true;
    modelColours.hasColors = true;
    ViewRegistration& reg = out.views[i];
    const Eigen::Vector3d centre = centroidOf(views[i].cloud);
    // A stage's result becomes the correction if it ran and stays within the guard; otherwise the previous
    // one is kept and the reason recorded.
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
    if (accept(pointToPlaneIcp(grids[i], model, Pose::Identity(), params.icp), reg.geometric, "robot pose kept",
               "point-to-plane")) {
      accept(coloredIcp(views[i].cloud, modelColours, reg.correction, params.colored), reg.colored,
             "point-to-plane result kept", "colored");
    }
    movedGrids[i] = transformed(grids[i], reg.correction);
    movedClouds[i] = transformed(views[i].cloud, reg.correction);
    registered.push_back(i);
  }

  Cloud fused, support;
  fused.hasColors = support.hasColors = true;
  for (std::size_t i = 0; i < views.size(); ++i) {
    append(fused, movedGrids[i]);
    for (const SurfacePoint& p : movedClouds[i].points) {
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
