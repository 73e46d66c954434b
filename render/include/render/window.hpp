#pragma once
// The window backend of the render interface: a GLFW window with an OpenGL 3.3 core context, and Dear
// ImGui on it (its GLFW and OpenGL 3 backends). Everything the drawables draw into an OffscreenTarget
// they draw here the same way, into the window's framebuffer between beginFrame() and endFrame().
// Nothing here includes GL, GLFW or ImGui headers; the UI code includes imgui.h for its widgets only.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/image.hpp"
#include "render/render_context.hpp"
#include "render/touch_gesture.hpp"

namespace skinlaser::render {

struct WindowParams {
  std::string title = "SkinLaser Console";
  int width = 1280;   ///< px, the window's client area
  int height = 800;   ///< px
  bool vsync = true;  ///< swap on the display's refresh
  /// Multisampling of the window (0: none). A software renderer (Mesa llvmpipe) spends more than twice the
  /// time per frame with 4 samples; a GPU hardly notices.
  int samples = 0;
  /// The UI font (TrueType) and its size in pixels; a missing file falls back to ImGui's built-in font
  /// scaled to about that size.
  std::string fontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  float fontSizePx = 24.0f;
};

class Window : public RenderContext {
 public:
  /// Opens the window (GLFW needs a display: X11 or Wayland; the error says when there is none), makes
  /// its context current and starts Dear ImGui on it. One Window per process.
  static Expected<std::unique_ptr<Window>> create(const WindowParams& params = {});

  virtual bool shouldClose() const = 0;
  virtual void requestClose() = 0;
  /// Processes the window system's events (input reaches ImGui's IO), waiting up to `seconds` for one
  /// (0: returns at once), so that an idle console does not spin.
  virtual void pollEvents(double seconds = 0.0) = 0;
  /// The fingers on a touchscreen now (pixels, origin at the window's top-left corner), read by
  /// pollEvents(); empty without a touchscreen. The first finger also moves the pointer (ImGui's mouse).
  virtual std::vector<TouchPoint> touches() const = 0;
  /// Where touches come from, or why there are none: "XInput 2.2: touchscreen ... (device 11)".
  virtual const std::string& touchInput() const = 0;
  /// Framebuffer size in pixels (may differ from the window size on scaled displays).
  virtual Eigen::Vector2i framebufferSize() const = 0;
  /// Binds the window's framebuffer, sets the viewport to all of it, clears colour (RGBA 0..1) and depth,
  /// and starts an ImGui frame.
  virtual void beginFrame(const Eigen::Vector4f& clearColor) = 0;
  /// Restricts drawing to a rectangle of the framebuffer (pixels, origin at the top-left corner, as ImGui
  /// places windows); beginFrame() and endFrame() reset it to the whole framebuffer.
  virtual void setViewport(int left, int top, int width, int height) = 0;
  /// Fills a rectangle of the framebuffer (pixels, origin at the top-left corner) with an opaque colour (RGB
  /// 0..1), now, before the ImGui frame is rendered over it. An opaque panel drawn this way instead of as a
  /// blended ImGui window background costs a software renderer (Mesa llvmpipe) a fraction of the time.
  virtual void fillRect(int left, int top, int width, int height, const Eigen::Vector3f& colour) = 0;
  /// Renders the ImGui frame over what was drawn. Then readFramebuffer() may capture it, before swap().
  virtual void endFrame() = 0;
  /// The framebuffer as drawn (RGB, top row first).
  virtual Expected<Image8> readFramebuffer() = 0;
  virtual void swap() = 0;
};

}  // namespace skinlaser::render
