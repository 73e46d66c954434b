#pragma once
// The console's 3D view: the face cloud drawn with the render library's drawables, an orbit camera that
// one finger (or the left mouse button) turns, two fingers (or the right button) pan and a pinch (or the
// wheel) zooms, plus on-screen buttons for touchscreens that report one finger only. Runs on the UI thread.
#include <optional>

#include "pipeline/cloud.hpp"
#include "pipeline/screen_selection.hpp"
#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/touch_gesture.hpp"
#include "render/window.hpp"

namespace skinlaser::app {

class CloudView {
 public:
  /// Shows this cloud (uploaded now; the GL context must be current), placed in the view by `model` (for a
  /// scan: the frontal camera's frame turned to the viewer's, so that the face looks at the operator).
  /// `refit`: frame it anew (a new scan), otherwise keep the operator's view (the same cloud recoloured).
  Expected<void> setCloud(const Cloud& cloud, const Eigen::Matrix4f& model, bool refit);
  void clear();
  bool empty() const { return !m_drawable.has_value(); }
  /// A mesh drawn over the cloud, in the cloud's frame (the plan's shots, path and the tool); an empty mesh
  /// removes it. The GL context must be current.
  Expected<void> setOverlay(const TriangleMesh& mesh);
  /// Highlights the flagged points of the cloud shown (one flag per point given to setCloud; empty: none).
  Expected<void> setHighlight(std::span<const std::uint8_t> flags);

  /// Reads the mouse / touch input over the view's rectangle (pixels, top-left origin) from ImGui and
  /// moves the camera; draws the cloud into that rectangle of the window.
  Expected<void> frame(render::Window& window, float left, float top, float width, float height);

  /// Camera steps for the on-screen buttons.
  void orbitBy(float yaw, float pitch) { m_camera.orbit(yaw, pitch); }
  void zoomBy(float factor) { m_camera.zoom(factor); }
  void refit();
  const render::OrbitCamera& camera() const { return m_camera; }
  /// The time the last frame took to compute and draw (not waiting for input): adapts how many points a
  /// moving view draws.
  void reportFrameSeconds(double seconds);
  /// Points of the level of detail in the last moving frame (before those facing away are left out).
  std::size_t lastMovingPointsDrawn() const { return m_lastMovingDrawn; }
  /// Whether one finger / the left button turns the view (off while the lasso draws with it).
  void setLeftDragOrbits(bool on) { m_leftDragOrbits = on; }
  /// The last frame's view of the cloud's points (their own frame -> the view rectangle's pixels), for
  /// the pure selection functions.
  ScreenView screenView() const;

 private:
  std::optional<render::PointCloudDrawable> m_drawable;
  std::optional<render::MeshDrawable> m_overlay;
  render::OrbitCamera m_camera;
  render::TwoFingerGesture m_gesture;
  Eigen::Vector3f m_lo = Eigen::Vector3f::Zero(), m_hi = Eigen::Vector3f::Zero();
  float m_spacing = 0.002f;
  float m_aspect = 1.0f;
  Eigen::Matrix4f m_model = Eigen::Matrix4f::Identity();
  int m_width = 1, m_height = 1;
  bool m_leftDragOrbits = true;
  /// While the view moves, at most m_movingBudget points are drawn (render::PointStyle::maxPoints), the
  /// ones facing the eye: the budget follows the measured frame time so that a moving frame takes about
  /// kMovingFrameSeconds (30 fps), never below kMinMovingPoints and up to every point on a fast GPU. After
  /// kFramesToSettle still frames all points are drawn again.
  static constexpr double kMovingFrameSeconds = 1.0 / 30.0;
  static constexpr double kMinMovingPoints = 8000.0;
  static constexpr int kFramesToSettle = 3;
  double m_movingBudget = 40000.0;
  std::size_t m_lastMovingDrawn = 0;
  Eigen::Matrix4f m_lastView = Eigen::Matrix4f::Zero(), m_lastProjection = Eigen::Matrix4f::Zero();
  int m_stillFrames = 0;
};

}  // namespace skinlaser::app
