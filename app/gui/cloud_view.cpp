#include "gui/cloud_view.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinlaser::app {

namespace {

constexpr float kOrbitPerPixel = 0.008f;  // rad per pixel dragged

}  // namespace

Expected<void> CloudView::setCloud(const Cloud& cloud, const Eigen::Matrix4f& model, bool refitView) {
  auto drawable = render::PointCloudDrawable::create(cloud);
  if (!drawable) return tl::unexpected(drawable.error());
  drawable->setModelMatrix(model);
  m_model = model;
  m_drawable = std::move(*drawable);
  if (m_overlay) m_overlay->setModelMatrix(model);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  std::size_t n = 0;
  for (const SurfacePoint& p : cloud.points) {
    if (!p.x.allFinite()) continue;
    const Eigen::Vector3f x = (model * p.x.homogeneous()).head<3>();
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
    ++n;
  }
  if (n == 0) {
    m_drawable.reset();
    return makeError(ErrorCode::Degenerate, "the cloud has no finite point");
  }
  m_lo = lo;
  m_hi = hi;
  m_spacing = m_drawable->pointSpacing();
  if (!(m_spacing > 0.0f)) {  // all points at one place: size the splats by the box
    m_spacing = std::max((hi - lo).maxCoeff(), 1e-4f) / 100.0f;
  }
  if (refitView) refit();
  return {};
}

void CloudView::clear() {
  m_drawable.reset();
  m_overlay.reset();
}

Expected<void> CloudView::setOverlay(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) {
    m_overlay.reset();
    return {};
  }
  auto drawable = render::MeshDrawable::create(mesh);
  if (!drawable) return tl::unexpected(drawable.error());
  drawable->setModelMatrix(m_model);
  m_overlay = std::move(*drawable);
  return {};
}

void CloudView::reportFrameSeconds(double seconds) {
  if (m_stillFrames >= kFramesToSettle || !(seconds > 0.0) || !m_drawable) return;
  // Fewer points when the moving frames are slower than the target, more (up to all) when well within it.
  const double count = static_cast<double>(m_drawable->pointCount());
  if (seconds > kMovingFrameSeconds) {
    m_movingBudget *= std::max(0.7, kMovingFrameSeconds / seconds);
  } else if (seconds < 0.75 * kMovingFrameSeconds) {
    m_movingBudget *= 1.1;
  }
  m_movingBudget = std::clamp(m_movingBudget, std::min(kMinMovingPoints, count), std::max(count, kMinMovingPoints));
}

Expected<void> CloudView::setHighlight(std::span<const std::uint8_t> flags) {
  if (!m_drawable) return {};
  return m_drawable->setHighlight(flags);
}

ScreenView CloudView::screenView() const {
  ScreenView v;
  v.view = (m_camera.viewMatrix() * m_model).cast<double>();
  v.projection = m_camera.projectionMatrix(m_aspect).cast<double>();
  v.width = m_width;
  v.height = m_height;
  return v;
}

void CloudView::refit() {
  m_camera.fit(m_lo, m_hi, m_aspect, 1.15f);
}

Expected<void> CloudView::frame(render::Window& window, float left, float top, float width, float height) {
  if (width < 2 || height < 2) return {};
  m_aspect = width / height;
  m_width = static_cast<int>(width);
  m_height = static_cast<int>(height);
  const ImGuiIO& io = ImGui::GetIO();
  const bool over = !io.WantCaptureMouse && io.MousePos.x >= left && io.MousePos.x < left + width &&
                    io.MousePos.y >= top && io.MousePos.y < top + height;
  // Two fingers pan (their midpoint) and pinch (their spread) where their midpoint is over the view; from
  // the second finger's touch until all are lifted the first finger (ImGui's mouse) does not orbit.
  const std::vector<render::TouchPoint> touches = window.touches();
  const render::TwoFingerStep fingers = m_gesture.update(touches);
  const bool fingersOver = fingers.centre.x() >= left && fingers.centre.x() < left + width &&
                           fingers.centre.y() >= top && fingers.centre.y() < top + height;
  if (fingers.moved && fingersOver) {
    m_camera.pan(fingers.pan.x() / height, fingers.pan.y() / height);
    m_camera.zoom(fingers.pinch);
  }
  if (over) {
    if (m_leftDragOrbits && !m_gesture.holding() && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2.0f)) {
      m_camera.orbit(-io.MouseDelta.x * kOrbitPerPixel, io.MouseDelta.y * kOrbitPerPixel);
    }
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right, 2.0f) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 2.0f)) {
      m_camera.pan(io.MouseDelta.x / height, io.MouseDelta.y / height);
    }
    if (io.MouseWheel != 0.0f) m_camera.zoom(std::pow(1.15f, io.MouseWheel));
  }
  if (!m_drawable) return {};
  window.setViewport(static_cast<int>(left), static_cast<int>(top), static_cast<int>(width), static_cast<int>(height));
  const Eigen::Matrix4f projection = m_camera.projectionMatrix(m_aspect);
  render::ViewParams view{m_camera.viewMatrix(), projection, static_cast<int>(width), static_cast<int>(height)};
  render::PointStyle style;
  const float pixelsPerUnit = 0.5f * projection(1, 1) * height / m_camera.distance();
  style.pointSizePx = std::clamp(2.5f * m_spacing * pixelsPerUnit, 1.0f, 16.0f);
  // While the view moves (and a few frames after), a subsample of the points that face the eye keeps the frame
  // rate up; at rest, every point (a floating point of noise with a stray normal among them).
  const bool moved = !view.view.isApprox(m_lastView, 1e-7f) || !projection.isApprox(m_lastProjection, 1e-7f);
  m_lastView = view.view;
  m_lastProjection = projection;
  m_stillFrames = moved ? 0 : m_stillFrames + 1;
  if (m_stillFrames < kFramesToSettle) {
    style.maxPoints = static_cast<std::size_t>(m_movingBudget);
    style.cullBackFacing = true;
    m_lastMovingDrawn = m_drawable->pointsDrawn(style);
  }
  if (auto drawn = m_drawable->draw(view, style); !drawn) return drawn;
  if (!m_overlay) return {};
  render::MeshStyle overlayStyle;
  overlayStyle.ambient = 0.65f;
  overlayStyle.cullHiddenFaces = false;
  return m_overlay->draw(view, overlayStyle);
}

}  // namespace skinlaser::app
