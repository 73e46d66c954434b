#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "gl_util.hpp"
#include "render/drawables.hpp"

namespace skinlaser::render {
namespace {

const char* kPointVertexShader = R"(#version 330 core
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aColor;  // alpha: 1 highlighted
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;
uniform float uPointSizePx;
uniform float uWorldRadius;
uniform float uPixelsPerUnit;  // pixels per world unit at eye distance 1
uniform int uLit;
uniform float uAmbient;
uniform int uUseDefaultColor;
uniform vec3 uDefaultColor;
uniform int uCullBack;
uniform vec3 uHighlightColor;
out vec3 vColor;
out float vSize;
void main() {
  vec4 eye = uModelView * vec4(aPosition, 1.0);
  gl_Position = uProjection * eye;
  float size = uPointSizePx;
  if (uWorldRadius > 0.0) size = 2.0 * uWorldRadius * uPixelsPerUnit / max(-eye.z, 1e-6);
  vSize = max(size, 1.0);
  gl_PointSize = vSize;
  vec3 n = uNormalMatrix * aNormal;
  if (uCullBack != 0 && dot(n, eye.xyz) > 0.0) {
    gl_Position = vec4(0.0, 0.0, 2.0, 1.0);  // beyond the far plane: clipped before it is set up
    vColor = vec3(0.0);
    vSize = 1.0;
    gl_PointSize = 1.0;
    return;
  }
  float shade = 1.0;
  if (uLit != 0 && dot(n, n) > 1e-12) {
    shade = uAmbient + (1.0 - uAmbient) * abs(dot(normalize(n), normalize(-eye.xyz)));
  }
  vec3 base = uUseDefaultColor != 0 ? uDefaultColor : aColor.rgb;
  vColor = mix(base, uHighlightColor, 0.7 * aColor.a) * shade;
}
)";

const char* kPointFragmentShader = R"(#version 330 core
in vec3 vColor;
in float vSize;
uniform int uRound;
out vec4 fragColor;
void main() {
  if (uRound != 0 && vSize >= 3.0) {
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) discard;
  }
  fragColor = vec4(vColor, 1.0);
}
)";

constexpr int kLevels = 5;  // subsamples of 1/2 ... 1/32

/// Spreads the low 21 bits of v to every third bit (for a 63-bit Morton code).
std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// The vertices along a Morton (z-order) curve through their bounding box: neighbours in space are mostly
/// neighbours in this order, so every k-th vertex of it is an even subsample whatever order the cloud had
/// (a mesh sampled triangle by triangle, a scan row by row).
std::vector<std::uint32_t> mortonOrder(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float extent = std::max((hi - lo).maxCoeff(), 1e-9f);
  const float scale = float((1 << 21) - 1) / extent;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f q = (points[i] - lo) * scale;
    keyed[i] = {spreadBits(std::uint64_t(q.x())) | spreadBits(std::uint64_t(q.y())) << 1 |
                    spreadBits(std::uint64_t(q.z())) << 2,
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(points.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

/// The median distance between consecutive points along the curve: about the cloud's point spacing.
float medianStep(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& curve) {
  if (curve.size() < 2) return 0.0f;
  std::vector<float> steps;
  steps.reserve(curve.size() - 1);
  for (std::size_t i = 1; i < curve.size(); ++i) steps.push_back((points[curve[i]] - points[curve[i - 1]]).norm());
  auto middle = steps.begin() + std::ptrdiff_t(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  return *middle;
}

/// Indices ordered so that each prefix of n / 2^l (l <= kLevels) holds every 2^l-th vertex along `curve`:
/// positions divisible by 2^kLevels first, then the other multiples of 2^(kLevels-1), ..., of 2, then the odd ones.
std::vector<std::uint32_t> subsamplingOrder(const std::vector<std::uint32_t>& curve) {
  const std::size_t n = curve.size();
  std::vector<std::uint32_t> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; i += std::size_t{1} << kLevels) order.push_back(curve[i]);
  for (int level = kLevels - 1; level >= 0; --level) {
    const std::size_t step = std::size_t{1} << level;
    for (std::size_t i = step; i < n; i += 2 * step) order.push_back(curve[i]);
  }
  return order;
}

/// The level of detail's step: every k-th point (k a power of two, at most 2^kLevels) so that at most
/// `maxPoints` of n are drawn (0: all).
std::size_t lodStep(std::size_t n, std::size_t maxPoints) {
  std::size_t k = 1;
  if (maxPoints > 0) {
    while (k < (std::size_t{1} << kLevels) && n / k > maxPoints) k *= 2;
  }
  return k;
}

struct PointVertex {
  float position[3];
  float normal[3];
  std::uint8_t color[4];
};

}  // namespace

struct PointCloudDrawable::Impl {
  GLuint program = 0;
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ebo = 0;  ///< the vertices in subsampling order: every 2^L-th first (L = kLevels), then the rest
  std::vector<std::uint32_t> vertexSource;  ///< per vertex, its point's index in the cloud
  GLsizei count = 0;
  float spacing = 0.0f;
  bool hasColors = false;
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();

  ~Impl() {
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ebo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(program);
  }
};

Expected<PointCloudDrawable> PointCloudDrawable::create(const Cloud& cloud) {
  std::vector<PointVertex> vertices;
  std::vector<std::uint32_t> vertexSource;
  vertices.reserve(cloud.size());
  for (std::size_t k = 0; k < cloud.points.size(); ++k) {
    const SurfacePoint& p = cloud.points[k];
    if (!isFinite(p.x)) continue;
    vertexSource.push_back(static_cast<std::uint32_t>(k));
    PointVertex v{};
    for (int i = 0; i < 3; ++i) {
      v.position[i] = p.x[i];
      v.normal[i] = (cloud.hasNormals && p.n.allFinite()) ? p.n[i] : 0.0f;
      v.color[i] = p.c[std::size_t(i)];
    }
    v.color[3] = 0;  // the highlight flag
    vertices.push_back(v);
  }

  auto impl = std::make_unique<Impl>();
  auto program = gl::buildProgram(kPointVertexShader, kPointFragmentShader, "point cloud");
  if (!program) return tl::unexpected(program.error());
  impl->program = *program;
  impl->count = static_cast<GLsizei>(vertices.size());
  impl->hasColors = cloud.hasColors;
  impl->vertexSource = std::move(vertexSource);

  glGenVertexArrays(1, &impl->vao);
  glBindVertexArray(impl->vao);
  glGenBuffers(1, &impl->vbo);
  glBindBuffer(GL_ARRAY_BUFFER, impl->vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(PointVertex)), vertices.data(), GL_STATIC_DRAW);
  const auto stride = GLsizei(sizeof(PointVertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(PointVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(PointVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(PointVertex, color)));
  std::vector<Eigen::Vector3f> positions(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    positions[i] = Eigen::Vector3f(vertices[i].position[0], vertices[i].position[1], vertices[i].position[2]);
  const std::vector<std::uint32_t> curve = mortonOrder(positions);
  impl->spacing = medianStep(positions, curve);
  const std::vector<std::uint32_t> order = subsamplingOrder(curve);
  glGenBuffers(1, &impl->ebo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, impl->ebo);  // kept in the vertex array's state
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(order.size() * sizeof(std::uint32_t)), order.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  if (auto ok = gl::checkError("uploading a point cloud"); !ok) return tl::unexpected(ok.error());
  return PointCloudDrawable(std::move(impl));
}

PointCloudDrawable::PointCloudDrawable(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
PointCloudDrawable::PointCloudDrawable(PointCloudDrawable&&) noexcept = default;
PointCloudDrawable& PointCloudDrawable::operator=(PointCloudDrawable&&) noexcept = default;
PointCloudDrawable::~PointCloudDrawable() = default;

std::size_t PointCloudDrawable::pointCount() const {
  return std::size_t(m_impl->count);
}

std::size_t PointCloudDrawable::pointsDrawn(const PointStyle& style) const {
  const auto n = std::size_t(m_impl->count);
  const std::size_t k = lodStep(n, style.maxPoints);
  return (n + k - 1) / k;
}

Expected<void> PointCloudDrawable::setHighlight(std::span<const std::uint8_t> selected) {
  const std::vector<std::uint32_t>& source = m_impl->vertexSource;
  if (!selected.empty() && selected.size() <= std::size_t(source.empty() ? 0 : source.back())) {
    return makeError(ErrorCode::InvalidArgument,
                     "point highlight: " + std::to_string(selected.size()) + " flags for a cloud with more points");
  }
  // The flag is the colour's alpha byte of each interleaved vertex (a separate one-byte attribute takes a
  // software renderer's slow vertex fetch).
  if (source.empty()) return {};
  glBindBuffer(GL_ARRAY_BUFFER, m_impl->vbo);
  auto* mapped = static_cast<std::uint8_t*>(
      glMapBufferRange(GL_ARRAY_BUFFER, 0, GLsizeiptr(source.size() * sizeof(PointVertex)), GL_MAP_WRITE_BIT));
  if (mapped == nullptr) {
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    return gl::checkError("highlighting points (mapping the vertices)");
  }
  for (std::size_t v = 0; v < source.size(); ++v) {
    const bool on = !selected.empty() && selected[source[v]] != 0;
    mapped[v * sizeof(PointVertex) + offsetof(PointVertex, color) + 3] = on ? 255 : 0;
  }
  glUnmapBuffer(GL_ARRAY_BUFFER);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  return gl::checkError("highlighting points");
}

float PointCloudDrawable::pointSpacing() const {
  return m_impl->spacing;
}

void PointCloudDrawable::setModelMatrix(const Eigen::Matrix4f& model) {
  m_impl->model = model;
}

Expected<void> PointCloudDrawable::draw(const ViewParams& view, const PointStyle& style) const {
  const Eigen::Matrix4f modelView = view.view * m_impl->model;
  const GLuint program = m_impl->program;
  glUseProgram(program);
  gl::setUniform(program, "uModelView", modelView);
  gl::setUniform(program, "uProjection", view.projection);
  gl::setUniform(program, "uNormalMatrix", gl::normalMatrix(modelView));
  // Level of detail: every k-th point (k a power of two, at most 2^kLevels), splats sqrt(k) wider.
  const std::size_t k = lodStep(std::size_t(m_impl->count), style.maxPoints);
  const float widen = std::sqrt(static_cast<float>(k));
  gl::setUniform(program, "uPointSizePx", std::max(std::round(style.pointSizePx * widen), 1.0f));
  gl::setUniform(program, "uWorldRadius", std::max(style.worldRadius * widen, 0.0f));
  gl::setUniform(program, "uPixelsPerUnit", 0.5f * view.projection(1, 1) * float(view.viewportHeight));
  gl::setUniform(program, "uLit", style.shading == Shading::Lambert ? 1 : 0);
  gl::setUniform(program, "uAmbient", style.ambient);
  gl::setUniform(program, "uUseDefaultColor", m_impl->hasColors ? 0 : 1);
  const Eigen::Vector3f defaultColor =
      Eigen::Vector3f(style.defaultColor[0], style.defaultColor[1], style.defaultColor[2]) / 255.0f;
  gl::setUniform(program, "uDefaultColor", defaultColor);
  gl::setUniform(program, "uRound", style.round ? 1 : 0);
  gl::setUniform(program, "uCullBack", style.cullBackFacing ? 1 : 0);
  const Eigen::Vector3f highlight =
      Eigen::Vector3f(style.highlightColor[0], style.highlightColor[1], style.highlightColor[2]) / 255.0f;
  gl::setUniform(program, "uHighlightColor", highlight);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glBindVertexArray(m_impl->vao);
  if (k == 1) {
    glDrawArrays(GL_POINTS, 0, m_impl->count);
  } else {
    const auto drawn = static_cast<GLsizei>((std::size_t(m_impl->count) + k - 1) / k);  // multiples of k
    glDrawElements(GL_POINTS, drawn, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glUseProgram(0);
  return gl::checkError("drawing a point cloud");
}

}  // namespace skinlaser::render
