#include "render/offscreen_target.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "gl_util.hpp"
#include "render/camera.hpp"

namespace skinlaser::render {

struct OffscreenTarget::Impl {
  GLuint framebuffer = 0;
  GLuint color = 0;  // renderbuffers (multisampled when samples > 1)
  GLuint depth = 0;
  // Single-sample copy for readback of a multisampled target.
  GLuint resolveFramebuffer = 0;
  GLuint resolveColor = 0;
  GLuint resolveDepth = 0;

  ~Impl() {
    const GLuint framebuffers[] = {framebuffer, resolveFramebuffer};
    const GLuint renderbuffers[] = {color, depth, resolveColor, resolveDepth};
    glDeleteFramebuffers(2, framebuffers);
    glDeleteRenderbuffers(4, renderbuffers);
  }
};

namespace {

Expected<void> makeFramebuffer(GLuint& framebuffer, GLuint& color, GLuint& depth, int width, int height, int samples) {
  glGenFramebuffers(1, &framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glGenRenderbuffers(1, &color);
  glBindRenderbuffer(GL_RENDERBUFFER, color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glGenRenderbuffers(1, &depth);
  glBindRenderbuffer(GL_RENDERBUFFER, depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04X", status);
    return makeError(ErrorCode::Unsupported, std::string("framebuffer incomplete (status ") + code + ")");
  }
  return gl::checkError("creating the offscreen framebuffer");
}

}  // namespace

Image16 toMillimetres(const DepthImage& depth) {
  Image16 out(depth.width, depth.height);
  for (std::size_t i = 0; i < depth.data.size(); ++i) {
    const double mm = std::round(double(depth.data[i]) * 1000.0);
    out.data[i] = (std::isfinite(mm) && mm > 0.0 && mm <= 65535.0) ? static_cast<std::uint16_t>(mm) : 0;
  }
  return out;
}

Expected<OffscreenTarget> OffscreenTarget::create(int width, int height, int samples) {
  if (width <= 0 || height <= 0)
    return makeError(ErrorCode::InvalidArgument, "offscreen target size must be positive, got " +
                                                     std::to_string(width) + "x" + std::to_string(height));
  GLint maxSize = 0, maxSamples = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_SAMPLES, &maxSamples);
  if (auto ok = gl::checkError("querying framebuffer limits (is a RenderContext current?)"); !ok)
    return tl::unexpected(ok.error());
  if (width > maxSize || height > maxSize)
    return makeError(ErrorCode::InvalidArgument, "offscreen target " + std::to_string(width) + "x" +
                                                     std::to_string(height) + " exceeds the driver limit " +
                                                     std::to_string(maxSize));
  samples = samples <= 1 ? 0 : std::min(samples, int(maxSamples));

  auto impl = std::make_unique<Impl>();
  if (auto ok = makeFramebuffer(impl->framebuffer, impl->color, impl->depth, width, height, samples); !ok)
    return tl::unexpected(ok.error());
  if (samples > 1) {
    if (auto ok = makeFramebuffer(impl->resolveFramebuffer, impl->resolveColor, impl->resolveDepth, width, height, 0);
        !ok)
      return tl::unexpected(ok.error());
  }
  glBindFramebuffer(GL_FRAMEBUFFER, impl->framebuffer);
  return OffscreenTarget(width, height, samples, std::move(impl));
}

OffscreenTarget::OffscreenTarget(int width, int height, int samples, std::unique_ptr<Impl> impl)
    : m_width(width), m_height(height), m_samples(samples), m_impl(std::move(impl)) {}
OffscreenTarget::OffscreenTarget(OffscreenTarget&&) noexcept = default;
OffscreenTarget& OffscreenTarget::operator=(OffscreenTarget&&) noexcept = default;
OffscreenTarget::~OffscreenTarget() = default;

void OffscreenTarget::bind() {
  glBindFramebuffer(GL_FRAMEBUFFER, m_impl->framebuffer);
  glViewport(0, 0, m_width, m_height);
}

void OffscreenTarget::clear(const Eigen::Vector4f& color) {
  bind();
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(color[0], color[1], color[2], color[3]);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

Expected<void> OffscreenTarget::resolve() {
  GLuint source = m_impl->framebuffer;
  if (m_samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_impl->framebuffer);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_impl->resolveFramebuffer);
    // Depth cannot be averaged: GL_NEAREST takes one sample per pixel.
    glBlitFramebuffer(0, 0, m_width, m_height, 0, 0, m_width, m_height, GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT,
                      GL_NEAREST);
    source = m_impl->resolveFramebuffer;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, source);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  return gl::checkError("resolving the offscreen framebuffer");
}

Expected<void> OffscreenTarget::readPixels(GLenum format, GLenum type, void* data, const char* what) {
  if (auto ok = resolve(); !ok) return tl::unexpected(ok.error());
  if (format != GL_DEPTH_COMPONENT) glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, m_width, m_height, format, type, data);
  glBindFramebuffer(GL_FRAMEBUFFER, m_impl->framebuffer);
  return gl::checkError(what);
}

Expected<void> OffscreenTarget::readColorBottomUp(std::vector<std::uint8_t>& rgba) {
  rgba.resize(std::size_t(m_width) * m_height * 4);
  return readPixels(GL_RGBA, GL_UNSIGNED_BYTE, rgba.data(), "glReadPixels(colour)");
}

Expected<void> OffscreenTarget::readDepthBufferBottomUp(std::vector<float>& depth) {
  depth.resize(std::size_t(m_width) * m_height);
  return readPixels(GL_DEPTH_COMPONENT, GL_FLOAT, depth.data(), "glReadPixels(depth)");
}

Expected<Image8> OffscreenTarget::readColor() {
  Image8 image(m_width, m_height, 4);
  if (auto ok = readPixels(GL_RGBA, GL_UNSIGNED_BYTE, image.data.data(), "glReadPixels(colour)"); !ok)
    return tl::unexpected(ok.error());
  // GL's first row is the bottom one.
  const std::size_t rowBytes = std::size_t(m_width) * 4;
  for (int y = 0; y < m_height / 2; ++y)
    std::swap_ranges(image.at(0, y), image.at(0, y) + rowBytes, image.at(0, m_height - 1 - y));
  return image;
}

Expected<std::vector<float>> OffscreenTarget::readDepthBuffer() {
  std::vector<float> raw;
  if (auto ok = readDepthBufferBottomUp(raw); !ok) return tl::unexpected(ok.error());
  const std::size_t w = std::size_t(m_width);
  for (int y = 0; y < m_height / 2; ++y)
    std::swap_ranges(raw.begin() + std::ptrdiff_t(y * w), raw.begin() + std::ptrdiff_t((y + 1) * w),
                     raw.begin() + std::ptrdiff_t((m_height - 1 - y) * w));
  return raw;
}

Expected<DepthImage> OffscreenTarget::readDepth(float nearPlane, float farPlane) {
  if (!(nearPlane > 0.0f) || !(farPlane > nearPlane))
    return makeError(ErrorCode::InvalidArgument, "readDepth needs 0 < near < far");
  auto raw = readDepthBuffer();
  if (!raw) return tl::unexpected(raw.error());
  DepthImage depth(m_width, m_height);
  for (std::size_t i = 0; i < raw->size(); ++i) depth.data[i] = linearDepth((*raw)[i], nearPlane, farPlane);
  return depth;
}

}  // namespace skinlaser::render
