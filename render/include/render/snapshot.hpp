#pragma once
// One-call offscreen rendering of a cloud or a mesh to an image (the `skinlaser snapshot` command,
// snapshot tests, thumbnails). Deterministic for a given input, driver and machine.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/image.hpp"
#include "pipeline/mesh.hpp"
#include "render/render_context.hpp"

namespace skinlaser::render {

struct SnapshotRequest {
  const Cloud* cloud = nullptr;        ///< not owned; exactly one of cloud / mesh is set
  const TriangleMesh* mesh = nullptr;  ///< not owned
  /// Drawn over the cloud or mesh (e.g. a plan's shots, render/plan_markers.hpp); not owned, may be null.
  /// The view is fitted to the cloud or mesh only.
  const TriangleMesh* overlay = nullptr;
  /// Placed in the world by this (cloud, mesh and overlay alike), e.g. viewFromPose(T_B_C) shows a scan's
  /// cloud as its frontal camera saw it, at yaw 0 and pitch 0.
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  /// The view is fitted to this box (in the input's frame) instead of the whole input, e.g. a face's regions.
  std::optional<Eigen::AlignedBox3f> fitBox;
  int width = 1280;
  int height = 800;
  /// View direction (degrees) of the OrbitCamera convention: yaw 0, pitch 0 looks at the front of an
  /// asset with +y up and +z towards the viewer; yaw > 0 turns towards its +x side, pitch > 0 from above.
  float yawDeg = 0.0f;
  float pitchDeg = 0.0f;
  float fovYDeg = 30.0f;
  float margin = 1.1f;  ///< fit: 1.0 = bounds touch the image border
  Rgb background = {48, 48, 56};
  float pointSizePx = 0.0f;   ///< 0 = about 3x the points' mean spacing, in pixels (closes gaps of random sampling)
  int samples = 4;            ///< MSAA samples (0 = none)
  std::size_t maxPoints = 0;  ///< a cloud's level of detail (PointStyle::maxPoints), 0 = every point
  /// One flag per point of the cloud: non-zero ones are drawn highlighted (PointCloudDrawable::setHighlight),
  /// as the Clean step shows what a pending polygon would delete. Empty: none.
  std::span<const std::uint8_t> highlight;
};

/// Renders with a fresh headless context (created and destroyed inside; any context that was current
/// on this thread is no longer current afterwards). Returns RGB, top row first.
Expected<Image8> renderSnapshot(const SnapshotRequest& request);
/// Same with a context the caller owns (made current here).
Expected<Image8> renderSnapshot(RenderContext& context, const SnapshotRequest& request);

}  // namespace skinlaser::render
