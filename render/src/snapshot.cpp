#include "render/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/image_compare.hpp"
#include "render/offscreen_target.hpp"

namespace skinlaser::render {
namespace {

constexpr float kDegToRad = 3.14159265358979f / 180.0f;

// Bounds of the finite points placed by `model`.
template <class Points, class Get>
bool placedBounds(const Points& points, Get get, const Eigen::Matrix4f& model, Eigen::Vector3f& lo,
                  Eigen::Vector3f& hi) {
  const Eigen::Matrix3f R = model.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = model.topRightCorner<3, 1>();
  bool any = false;
  for (const auto& p : points) {
    const Eigen::Vector3f& x = get(p);
    if (!x.allFinite()) continue;
    const Eigen::Vector3f v = R * x + t;
    lo = any ? lo.cwiseMin(v) : v;
    hi = any ? hi.cwiseMax(v) : v;
    any = true;
  }
  return any;
}

// Mean spacing of the points on their surface (world units): the surface area is estimated by the
// cells of a voxel grid that the points occupy, on the finest grid that still holds about four points
// per occupied cell (so that sparse clouds are not mistaken for small surfaces).
float estimateSpacing(const Cloud& cloud, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (isFinite(p.x)) points.push_back(p.x);
  const float diagonal = (hi - lo).norm();
  if (points.size() < 2 || !(diagonal > 0.0f)) return diagonal > 0.0f ? diagonal : 1.0f;
  std::vector<std::uint64_t> keys(points.size());
  auto occupiedCells = [&](float h) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f c = ((points[i] - lo) / h).array().floor();
      keys[i] = (std::uint64_t(c.x()) << 42) | (std::uint64_t(c.y()) << 21) | std::uint64_t(c.z());
    }
    std::sort(keys.begin(), keys.end());
    return std::size_t(std::unique(keys.begin(), keys.end()) - keys.begin());
  };
  float h = diagonal / 4.0f;
  std::size_t cells = occupiedCells(h);
  // Up to 2^20 cells per axis keeps the keys within their 21 bits.
  for (int level = 0; level < 16; ++level) {
    const std::size_t finer = occupiedCells(0.5f * h);
    if (4 * finer > points.size()) break;
    h *= 0.5f;
    cells = finer;
  }
  return std::sqrt(float(cells) * h * h / float(points.size()));
}

// Point diameter in pixels at the target distance: three mean spacings close the gaps of randomly sampled surfaces.
float autoPointSize(float spacing, const OrbitCamera& camera, const Eigen::Matrix4f& projection, int height) {
  const float pixelsPerUnit = 0.5f * projection(1, 1) * float(height) / camera.distance();
  return std::clamp(std::round(3.0f * spacing * pixelsPerUnit), 1.0f, 16.0f);
}

}  // namespace

Expected<Image8> renderSnapshot(const SnapshotRequest& request) {
  auto context = createHeadlessContext();
  if (!context) return tl::unexpected(context.error());
  return renderSnapshot(**context, request);
}

Expected<Image8> renderSnapshot(RenderContext& context, const SnapshotRequest& request) {
  if ((request.cloud == nullptr) == (request.mesh == nullptr))
    return makeError(ErrorCode::InvalidArgument, "snapshot needs exactly one of a cloud or a mesh");
  if (request.width <= 0 || request.height <= 0 || request.width > 16384 || request.height > 16384)
    return makeError(ErrorCode::InvalidArgument, "snapshot size out of range: " + std::to_string(request.width) + "x" +
                                                     std::to_string(request.height));
  if (!std::isfinite(request.yawDeg) || !std::isfinite(request.pitchDeg) || !(request.fovYDeg > 1.0f) ||
      !(request.fovYDeg < 170.0f))
    return makeError(ErrorCode::InvalidArgument, "snapshot yaw, pitch or field of view out of range");

  Eigen::Vector3f lo, hi;
  if (!request.model.allFinite()) return makeError(ErrorCode::InvalidArgument, "snapshot: model matrix not finite");
  const bool any =
      request.cloud ? placedBounds(
                          request.cloud->points, [](const SurfacePoint& p) -> const Eigen::Vector3f& { return p.x; },
                          request.model, lo, hi)
                    : placedBounds(
                          request.mesh->vertices, [](const Eigen::Vector3f& v) -> const Eigen::Vector3f& { return v; },
                          request.model, lo, hi);
  if (!any) return makeError(ErrorCode::Degenerate, "snapshot: nothing to render (no finite points or vertices)");
  Eigen::Vector3f fitLo = lo, fitHi = hi;
  if (request.fitBox && !request.fitBox->isEmpty()) {
    std::vector<Eigen::Vector3f> corners;
    for (int k = 0; k < 8; ++k)
      corners.push_back(request.fitBox->corner(static_cast<Eigen::AlignedBox3f::CornerType>(k)));
    placedBounds(
        corners, [](const Eigen::Vector3f& v) -> const Eigen::Vector3f& { return v; }, request.model, fitLo, fitHi);
  }
  if (request.mesh && request.mesh->triangles.empty())
    return makeError(ErrorCode::Degenerate, "snapshot: the mesh has no triangles");

  if (auto ok = context.makeCurrent(); !ok) return tl::unexpected(ok.error());
  auto target = OffscreenTarget::create(request.width, request.height, request.samples);
  if (!target) return tl::unexpected(target.error());

  const float aspect = float(request.width) / float(request.height);
  OrbitCamera camera;
  camera.setFovY(request.fovYDeg * kDegToRad);
  camera.setYawPitch(request.yawDeg * kDegToRad, request.pitchDeg * kDegToRad);
  camera.fit(fitLo, fitHi, aspect, request.margin);
  ViewParams view{camera.viewMatrix(), camera.projectionMatrix(aspect), request.width, request.height};

  const Eigen::Vector4f background(request.background[0] / 255.0f, request.background[1] / 255.0f,
                                   request.background[2] / 255.0f, 1.0f);
  target->clear(background);
  if (request.cloud) {
    auto drawable = PointCloudDrawable::create(*request.cloud);
    if (!drawable) return tl::unexpected(drawable.error());
    drawable->setModelMatrix(request.model);
    if (!request.highlight.empty()) {
      if (auto ok = drawable->setHighlight(request.highlight); !ok) return tl::unexpected(ok.error());
    }
    PointStyle style;
    style.maxPoints = request.maxPoints;
    // Spacing in the cloud's own frame (a rigid model matrix keeps it).
    Eigen::Vector3f ownLo = lo, ownHi = hi;
    bounds(*request.cloud, ownLo, ownHi);
    style.pointSizePx = request.pointSizePx > 0.0f ? request.pointSizePx
                                                   : autoPointSize(estimateSpacing(*request.cloud, ownLo, ownHi),
                                                                   camera, view.projection, request.height);
    if (auto ok = drawable->draw(view, style); !ok) return tl::unexpected(ok.error());
  } else {
    auto drawable = MeshDrawable::create(*request.mesh);
    if (!drawable) return tl::unexpected(drawable.error());
    drawable->setModelMatrix(request.model);
    if (auto ok = drawable->draw(view); !ok) return tl::unexpected(ok.error());
  }
  if (request.overlay && !request.overlay->triangles.empty()) {
    auto drawable = MeshDrawable::create(*request.overlay);
    if (!drawable) return tl::unexpected(drawable.error());
    drawable->setModelMatrix(request.model);
    if (auto ok = drawable->draw(view); !ok) return tl::unexpected(ok.error());
  }
  auto rgba = target->readColor();
  if (!rgba) return tl::unexpected(rgba.error());
  return convertChannels(*rgba, 3);
}

}  // namespace skinlaser::render
