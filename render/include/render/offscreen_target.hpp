#pragma once
// An offscreen framebuffer (colour RGBA8 + depth24), optionally multisampled, with readback of colour
// and of linear metric depth. Needs a current RenderContext for its whole life.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "pipeline/error.hpp"
#include "pipeline/image.hpp"

namespace skinlaser::render {

/// Float depth image, row-major, top row first: metres along the optical axis (camera z in the
/// OpenCV frame, -z in the GL eye frame). Background (nothing drawn) is +infinity.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<float> data;

  DepthImage() = default;
  DepthImage(int w, int h) : width(w), height(h), data(std::size_t(w) * h, std::numeric_limits<float>::infinity()) {}
  float& at(int x, int y) { return data[std::size_t(y) * width + x]; }
  float at(int x, int y) const { return data[std::size_t(y) * width + x]; }
};

/// Depth in millimetres (rounded; 0 where invalid, infinite or beyond 65.535 m): the RGB-D camera format.
Image16 toMillimetres(const DepthImage& depth);

class OffscreenTarget {
 public:
  /// samples: 0 or 1 = no multisampling; 2..8 = MSAA, resolved on readback.
  static Expected<OffscreenTarget> create(int width, int height, int samples = 0);

  OffscreenTarget(OffscreenTarget&&) noexcept;
  OffscreenTarget& operator=(OffscreenTarget&&) noexcept;
  ~OffscreenTarget();

  int width() const { return m_width; }
  int height() const { return m_height; }
  int samples() const { return m_samples; }

  /// Binds the framebuffer and sets the viewport to the whole target.
  void bind();
  /// Binds, then clears colour (RGBA in 0..1) and depth (to the far plane).
  void clear(const Eigen::Vector4f& color);
  /// Colour as RGBA, top row first.
  Expected<Image8> readColor();
  /// Linear depth for a perspective projection with these near/far planes (the ones the frame was
  /// drawn with; any projection whose third and fourth rows are those of perspective() or
  /// projectionFromIntrinsics() qualifies). Background is +infinity.
  Expected<DepthImage> readDepth(float nearPlane, float farPlane);
  /// Raw depth-buffer values in [0, 1], top row first.
  Expected<std::vector<float>> readDepthBuffer();
  /// Readback into caller storage (resized to width * height pixels, so a buffer kept from frame to
  /// frame is not reallocated), in GL row order: bottom row first. Colour is RGBA.
  Expected<void> readColorBottomUp(std::vector<std::uint8_t>& rgba);
  Expected<void> readDepthBufferBottomUp(std::vector<float>& depth);

 private:
  struct Impl;
  OffscreenTarget(int width, int height, int samples, std::unique_ptr<Impl> impl);
  Expected<void> resolve();
  Expected<void> readPixels(unsigned format, unsigned type, void* data, const char* what);

  int m_width = 0;
  int m_height = 0;
  int m_samples = 0;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::render
