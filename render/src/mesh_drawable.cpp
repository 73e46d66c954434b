#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "gl_util.hpp"
#include "render/drawables.hpp"
#include "render/image_compare.hpp"

namespace skinlaser::render {
namespace {

// One program per colour source and shading, specialised at compile time: a software rasteriser runs
// the fragment shader for every block of pixels that each triangle touches, so on dense meshes uniform
// branches and unused varyings cost time. SOURCE: 0 default colour, 1 vertex colours, 2 texture; LIT:
// Lambert shading.
const char* kMeshVertexShader = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in vec3 aColor;
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;
#if LIT
out vec3 vEye;
out vec3 vNormal;
#endif
#if SOURCE == 2
out vec2 vUv;
#elif SOURCE == 1
out vec3 vColor;
#endif
void main() {
  vec4 eye = uModelView * vec4(aPosition, 1.0);
  gl_Position = uProjection * eye;
#if LIT
  vEye = eye.xyz;
  vNormal = uNormalMatrix * aNormal;
#endif
#if SOURCE == 2
  vUv = aUv;
#elif SOURCE == 1
  vColor = aColor;
#endif
}
)";

const char* kMeshFragmentShader = R"(
#if LIT
in vec3 vEye;
in vec3 vNormal;
uniform float uAmbient;
#endif
#if SOURCE == 2
in vec2 vUv;
uniform sampler2D uTexture;
#elif SOURCE == 1
in vec3 vColor;
#else
uniform vec3 uDefaultColor;
#endif
out vec4 fragColor;
void main() {
#if SOURCE == 2
  vec3 base = texture(uTexture, vUv).rgb;
#elif SOURCE == 1
  vec3 base = vColor;
#else
  vec3 base = uDefaultColor;
#endif
  float shade = 1.0;
#if LIT
  // Faceted when there are no normals.
  vec3 n = dot(vNormal, vNormal) < 1e-12 ? cross(dFdx(vEye), dFdy(vEye)) : vNormal;
  shade = uAmbient + (1.0 - uAmbient) * abs(dot(normalize(n), normalize(-vEye)));
#endif
  fragColor = vec4(base * shade, 1.0);
}
)";

constexpr int kColorSources = 3;

struct MeshProgram {
  GLuint program = 0;
  GLint modelView = -1, projection = -1, normalMatrix = -1, ambient = -1, defaultColor = -1, texture = -1;
};

Expected<MeshProgram> buildMeshProgram(int source, bool lit) {
  const std::string defines = std::string("#version 330 core\n#define SOURCE ") + std::to_string(source) +
                              "\n#define LIT " + (lit ? "1" : "0") + "\n";
  const std::string vertex = defines + kMeshVertexShader, fragment = defines + kMeshFragmentShader;
  auto program = gl::buildProgram(vertex.c_str(), fragment.c_str(), "mesh");
  if (!program) return tl::unexpected(program.error());
  MeshProgram p;
  p.program = *program;
  p.modelView = glGetUniformLocation(p.program, "uModelView");
  p.projection = glGetUniformLocation(p.program, "uProjection");
  p.normalMatrix = glGetUniformLocation(p.program, "uNormalMatrix");
  p.ambient = glGetUniformLocation(p.program, "uAmbient");
  p.defaultColor = glGetUniformLocation(p.program, "uDefaultColor");
  p.texture = glGetUniformLocation(p.program, "uTexture");
  return p;
}

struct MeshVertex {
  float position[3];
  float normal[3];
  float uv[2];
  std::uint8_t color[4];
};

/// +1 or -1 when the triangles form closed surfaces: every edge shared by exactly two triangles that
/// run through it in opposite directions (vertices within a millionth of the bounding box diagonal of
/// each other count as one, so that texture seams do not open the surface), every surface enclosing a
/// volume of the same sign: +1 for triangles wound counter-clockwise seen from outside. 0 otherwise.
int closedOrientation(const TriangleMesh& mesh, const Eigen::AlignedBox3f& box) {
  const std::size_t n = mesh.vertices.size();
  const double diagonal = double(box.diagonal().norm());
  if (n == 0 || mesh.triangles.empty() || !(diagonal > 0.0) || !std::isfinite(diagonal)) return 0;
  const double cell = 1e-6 * diagonal;
  const Eigen::Vector3d lo = box.min().cast<double>(), center = box.center().cast<double>();

  // Weld coincident vertices: ids of the cells of a grid of pitch `cell` (at most 10^6 + 1 cells per
  // axis, 21 bits each of a key).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (mesh.vertices[i].cast<double>() - lo) / cell;
    const auto axis = [](double v) { return std::uint64_t(std::clamp<long long>(std::llround(v), 0, (1 << 21) - 1)); };
    keys[i] = {(axis(q.x()) << 42) | (axis(q.y()) << 21) | axis(q.z()), std::uint32_t(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> weld(n);
  std::uint32_t welded = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0 && keys[i].first != keys[i - 1].first) ++welded;
    weld[keys[i].second] = welded;
  }
  const std::size_t ids = std::size_t(welded) + 1;

  // Every directed edge a -> b, filed under its smaller end: closed and consistently oriented when each
  // undirected edge appears exactly once in each direction. Connected surfaces (joined through shared
  // vertices) and their enclosed volumes on the side.
  std::vector<std::uint32_t> start(ids + 1, 0);
  std::vector<std::uint32_t> parent(ids);
  for (std::uint32_t i = 0; i < ids; ++i) parent[i] = i;
  const auto root = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles) {
    const std::uint32_t a = weld[t[0]], b = weld[t[1]], c = weld[t[2]];
    if (a == b || b == c || a == c) return 0;
    ++start[std::min(a, b) + 1];
    ++start[std::min(b, c) + 1];
    ++start[std::min(c, a) + 1];
    parent[root(b)] = root(a);
    parent[root(c)] = root(a);
  }
  std::vector<double> volume(ids, 0.0);
  std::vector<bool> surface(ids, false);  // a root with triangles
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d p0 = mesh.vertices[t[0]].cast<double>() - center;
    const Eigen::Vector3d p1 = mesh.vertices[t[1]].cast<double>() - center;
    const Eigen::Vector3d p2 = mesh.vertices[t[2]].cast<double>() - center;
    const std::uint32_t r = root(weld[t[0]]);
    volume[r] += p0.dot(p1.cross(p2));
    surface[r] = true;
  }
  for (std::size_t i = 0; i < ids; ++i) start[i + 1] += start[i];
  // Entry: the other end, times two, plus one when the edge runs from the larger end to the smaller.
  std::vector<std::uint64_t> entries(start[ids]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  const auto add = [&](std::uint32_t from, std::uint32_t to) {
    const std::uint32_t low = std::min(from, to), high = std::max(from, to);
    entries[fill[low]++] = 2 * std::uint64_t(high) + (from > to ? 1 : 0);
  };
  for (const auto& t : mesh.triangles) {
    const std::uint32_t a = weld[t[0]], b = weld[t[1]], c = weld[t[2]];
    add(a, b);
    add(b, c);
    add(c, a);
  }
  for (std::size_t i = 0; i < ids; ++i) {
    const auto first = entries.begin() + std::ptrdiff_t(start[i]),
               last = entries.begin() + std::ptrdiff_t(start[i + 1]);
    std::sort(first, last);
    if ((last - first) % 2 != 0) return 0;
    for (auto e = first; e != last; e += 2) {
      // A pair (2h, 2h + 1): one edge each way; anything else is a border or a non-manifold edge.
      if (e[0] % 2 != 0 || e[1] != e[0] + 1 || (e + 2 != last && e[2] / 2 == e[0] / 2)) return 0;
    }
  }
  // Every surface wound the same way round.
  int orientation = 0;
  for (std::uint32_t i = 0; i < ids; ++i) {
    if (!surface[i]) continue;
    if (!std::isfinite(volume[i]) || volume[i] == 0.0) return 0;
    const int sign = volume[i] > 0.0 ? 1 : -1;
    if (orientation != 0 && sign != orientation) return 0;
    orientation = sign;
  }
  return orientation;
}

/// A run of consecutive triangles, so that runs facing away from the camera as a whole are not even
/// submitted: a cone (unit axis, half-angle) holding the outward unit normals of its triangles and a
/// sphere holding their vertices.
struct TriangleRun {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  double halfAngle = 4.0;  // > pi: never skipped
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

constexpr std::size_t kRunTriangles = 64;

std::vector<TriangleRun> triangleRuns(const TriangleMesh& mesh, int orientation) {
  const std::size_t count = mesh.triangles.size();
  std::vector<TriangleRun> runs((count + kRunTriangles - 1) / kRunTriangles);
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    TriangleRun& run = runs[r];
    const std::size_t begin = r * kRunTriangles, end = std::min(count, begin + kRunTriangles);
    Eigen::AlignedBox3d box;
    normals.clear();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t t = begin; t < end; ++t) {
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>(), b = mesh.vertices[tri[1]].cast<double>(),
                            c = mesh.vertices[tri[2]].cast<double>();
      box.extend(a).extend(b).extend(c);
      const Eigen::Vector3d n = double(orientation) * (b - a).cross(c - a);
      if (!(n.norm() > 0.0)) continue;  // no area: never drawn
      normals.push_back(n.normalized());
      sum += normals.back();
    }
    run.center = box.center();
    for (std::size_t t = begin; t < end; ++t)
      for (const std::uint32_t v : mesh.triangles[t])
        run.radius = std::max(run.radius, (mesh.vertices[v].cast<double>() - run.center).norm());
    if (!(sum.norm() > 1e-9 * double(std::max<std::size_t>(normals.size(), 1)))) continue;
    run.axis = sum.normalized();
    run.halfAngle = 0.0;
    for (const Eigen::Vector3d& n : normals)
      run.halfAngle = std::max(run.halfAngle, std::acos(std::clamp(run.axis.dot(n), -1.0, 1.0)));
  }
  return runs;
}

}  // namespace

struct MeshDrawable::Impl {
  std::array<MeshProgram, 2 * kColorSources> programs;  // built on first use: [source * 2 + lit]
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ibo = 0;
  GLuint texture = 0;
  GLsizei indexCount = 0;
  bool hasColors = false;
  int orientation = 0;  // closedOrientation()
  Eigen::AlignedBox3f box;
  std::vector<TriangleRun> runs;  // of closed meshes
  std::vector<GLsizei> drawCounts;
  std::vector<const void*> drawOffsets;
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();

  ~Impl() {
    const GLuint buffers[] = {vbo, ibo};
    glDeleteBuffers(2, buffers);
    glDeleteVertexArrays(1, &vao);
    glDeleteTextures(1, &texture);
    for (const MeshProgram& p : programs) glDeleteProgram(p.program);
  }

  Expected<const MeshProgram*> program(int source, bool lit) {
    MeshProgram& p = programs[std::size_t(source * 2 + (lit ? 1 : 0))];
    if (p.program == 0) {
      auto built = buildMeshProgram(source, lit);
      if (!built) return tl::unexpected(built.error());
      p = *built;
    }
    return &p;
  }

  /// The faces that cannot be seen through mvp (GL_BACK or GL_FRONT with counter-clockwise front
  /// faces), or GL_NONE when every face may be. A closed surface seen from outside shows only the faces
  /// turned towards the camera; "outside" is certain when the whole bounding box lies in front of the
  /// near plane (which also keeps that plane from cutting the surface open).
  GLenum hiddenFaces(const Eigen::Matrix4f& mvp) const {
    if (orientation == 0) return GL_NONE;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector4f q = mvp * box.corner(Eigen::AlignedBox3f::CornerType(i)).homogeneous();
      if (!(q.w() > 0.0f) || !(q.z() + q.w() > 1e-5f * q.w())) return GL_NONE;
    }
    // The projective map's Jacobian has the sign of det(mvp): negative for a GL projection of an
    // unmirrored model, which shows counter-clockwise (seen from outside) faces counter-clockwise when
    // they face the camera.
    const double det = mvp.cast<double>().determinant();
    if (!std::isfinite(det) || det == 0.0) return GL_NONE;
    const bool ccwFacesCamera = (det < 0.0) == (orientation > 0);
    return ccwFacesCamera ? GL_BACK : GL_FRONT;
  }

  /// With hidden faces culled: the index ranges (drawCounts, drawOffsets) of the runs that may face the
  /// eye of a perspective projection, in their order. A run faces away as a whole when every normal of
  /// its cone makes more than acos(-radius / distance) with the direction from its sphere's centre to
  /// the eye (plus a margin). False when every triangle is to be drawn.
  bool visibleRuns(const Eigen::Matrix4f& modelView, const Eigen::Matrix4f& projection) {
    const bool perspective = projection(3, 0) == 0.0f && projection(3, 1) == 0.0f && projection(3, 2) != 0.0f &&
                             projection(3, 3) == 0.0f && projection(0, 3) == 0.0f && projection(1, 3) == 0.0f;
    if (!perspective || runs.empty()) return false;
    const Eigen::Matrix4d inverse = modelView.cast<double>().inverse();
    if (!inverse.allFinite() || inverse(3, 3) == 0.0) return false;
    const Eigen::Vector3d eye = inverse.col(3).head<3>() / inverse(3, 3);
    constexpr double kMargin = 0.05;  // rad
    drawCounts.clear();
    drawOffsets.clear();
    const std::size_t triangles = std::size_t(indexCount) / 3;
    std::size_t rangeEnd = 0;  // first index after the last range
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const TriangleRun& run = runs[r];
      const Eigen::Vector3d toEye = eye - run.center;
      const double distance = toEye.norm();
      bool hidden = false;
      if (run.halfAngle < std::numbers::pi && distance > run.radius) {
        const double angle = std::acos(std::clamp(run.axis.dot(toEye) / distance, -1.0, 1.0));
        hidden = angle > run.halfAngle + std::acos(-run.radius / distance) + kMargin;
      }
      if (hidden) continue;
      const std::size_t first = r * kRunTriangles * 3,
                        count = std::min(triangles * 3, first + kRunTriangles * 3) - first;
      if (!drawCounts.empty() && first == rangeEnd) {
        drawCounts.back() += GLsizei(count);
      } else {
        drawCounts.push_back(GLsizei(count));
        drawOffsets.push_back(reinterpret_cast<const void*>(first * sizeof(std::uint32_t)));
      }
      rangeEnd = first + count;
    }
    return true;
  }
};

Expected<MeshDrawable> MeshDrawable::create(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  const bool normals = mesh.hasNormals(), uvs = mesh.hasUvs(), colors = mesh.hasColors();
  std::vector<MeshVertex> vertices(n);
  bool finite = true;
  Eigen::AlignedBox3f box;
  for (std::size_t i = 0; i < n; ++i) {
    MeshVertex& v = vertices[i];
    for (int k = 0; k < 3; ++k) {
      v.position[k] = mesh.vertices[i][k];
      v.normal[k] = normals ? mesh.normals[i][k] : 0.0f;
      v.color[k] = colors ? mesh.colors[i][std::size_t(k)] : 255;
    }
    v.color[3] = 255;
    v.uv[0] = uvs ? mesh.uvs[i].x() : 0.0f;
    v.uv[1] = uvs ? mesh.uvs[i].y() : 0.0f;
    finite = finite && mesh.vertices[i].allFinite();
    box.extend(mesh.vertices[i]);
  }
  std::vector<std::uint32_t> indices;
  indices.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    if (t[0] >= n || t[1] >= n || t[2] >= n)
      return makeError(ErrorCode::InvalidArgument, "mesh triangle index out of range");
    indices.insert(indices.end(), t.begin(), t.end());
  }

  auto impl = std::make_unique<Impl>();
  impl->indexCount = static_cast<GLsizei>(indices.size());
  impl->hasColors = colors;
  impl->box = box;
  impl->orientation = finite ? closedOrientation(mesh, box) : 0;
  if (impl->orientation != 0) impl->runs = triangleRuns(mesh, impl->orientation);
  const bool textured = mesh.hasTexture() && uvs;
  // The default style's program now, so that shader errors surface here.
  if (auto program = impl->program(textured ? 2 : (colors ? 1 : 0), true); !program)
    return tl::unexpected(program.error());

  glGenVertexArrays(1, &impl->vao);
  glBindVertexArray(impl->vao);
  glGenBuffers(1, &impl->vbo);
  glBindBuffer(GL_ARRAY_BUFFER, impl->vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(MeshVertex)), vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &impl->ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, impl->ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)), indices.data(),
               GL_STATIC_DRAW);
  const auto stride = GLsizei(sizeof(MeshVertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, uv)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 3, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(offsetof(MeshVertex, color)));
  glBindVertexArray(0);

  if (textured) {
    const Image8 rgba = convertChannels(mesh.texture, 4);
    glGenTextures(1, &impl->texture);
    glBindTexture(GL_TEXTURE_2D, impl->texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0 of the upload is the image's top row, so texture coordinate t = v samples row v * H from
    // the top: the glTF convention, no flip.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, rgba.width, rgba.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glBindTexture(GL_TEXTURE_2D, 0);
  }
  if (auto ok = gl::checkError("uploading a mesh"); !ok) return tl::unexpected(ok.error());
  return MeshDrawable(std::move(impl));
}

MeshDrawable::MeshDrawable(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
MeshDrawable::MeshDrawable(MeshDrawable&&) noexcept = default;
MeshDrawable& MeshDrawable::operator=(MeshDrawable&&) noexcept = default;
MeshDrawable::~MeshDrawable() = default;

std::size_t MeshDrawable::triangleCount() const {
  return std::size_t(m_impl->indexCount / 3);
}

bool MeshDrawable::closed() const {
  return m_impl->orientation != 0;
}

void MeshDrawable::setModelMatrix(const Eigen::Matrix4f& model) {
  m_impl->model = model;
}

Expected<void> MeshDrawable::draw(const ViewParams& view, const MeshStyle& style) const {
  const Eigen::Matrix4f modelView = view.view * m_impl->model;
  const bool textured = style.useTexture && m_impl->texture != 0;
  const bool lit = style.shading == Shading::Lambert;
  auto program = m_impl->program(textured ? 2 : (m_impl->hasColors ? 1 : 0), lit);
  if (!program) return tl::unexpected(program.error());
  const MeshProgram& p = **program;
  glUseProgram(p.program);
  glUniformMatrix4fv(p.modelView, 1, GL_FALSE, modelView.data());
  glUniformMatrix4fv(p.projection, 1, GL_FALSE, view.projection.data());
  const Eigen::Matrix3f normalMatrix = gl::normalMatrix(modelView);
  glUniformMatrix3fv(p.normalMatrix, 1, GL_FALSE, normalMatrix.data());
  glUniform1f(p.ambient, style.ambient);
  const Eigen::Vector3f defaultColor =
      Eigen::Vector3f(style.defaultColor[0], style.defaultColor[1], style.defaultColor[2]) / 255.0f;
  glUniform3fv(p.defaultColor, 1, defaultColor.data());
  glUniform1i(p.texture, 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, textured ? m_impl->texture : 0);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  const GLenum hidden = style.cullHiddenFaces ? m_impl->hiddenFaces(view.projection * modelView) : GL_NONE;
  if (hidden != GL_NONE) {
    glEnable(GL_CULL_FACE);
    glFrontFace(GL_CCW);
    glCullFace(hidden);
  } else {
    glDisable(GL_CULL_FACE);
  }
  glBindVertexArray(m_impl->vao);
  if (hidden != GL_NONE && m_impl->visibleRuns(modelView, view.projection)) {
    if (!m_impl->drawCounts.empty())
      glMultiDrawElements(GL_TRIANGLES, m_impl->drawCounts.data(), GL_UNSIGNED_INT, m_impl->drawOffsets.data(),
                          GLsizei(m_impl->drawCounts.size()));
  } else {
    glDrawElements(GL_TRIANGLES, m_impl->indexCount, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glDisable(GL_CULL_FACE);
  glBindTexture(GL_TEXTURE_2D, 0);
  glUseProgram(0);
  return gl::checkError("drawing a mesh");
}

}  // namespace skinlaser::render
