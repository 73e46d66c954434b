#pragma once
// GPU drawables: data uploaded once (VBOs/VAOs), drawn many times. Create, draw and destroy them
// while the same RenderContext is current. Lighting is a headlight (light at the eye): Lambert plus
// ambient, two-sided.
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <span>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/mesh.hpp"

namespace skinlaser::render {

/// Matrices and viewport of one frame (view maps world to the GL eye frame, see camera.hpp).
struct ViewParams {
  Eigen::Matrix4f view = Eigen::Matrix4f::Identity();
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();
  int viewportWidth = 1;
  int viewportHeight = 1;
};

enum class Shading {
  Lambert,  ///< ambient + (1 - ambient) * |n . l| with the light at the eye
  Unlit,    ///< the colour as is
};

struct PointStyle {
  float pointSizePx = 3.0f;            ///< point diameter in pixels (used when worldRadius is 0)
  float worldRadius = 0.0f;            ///< > 0: world-size splats of this radius (world units), size varies with depth
  bool round = true;                   ///< discs instead of squares (for points of 3 px and more)
  Shading shading = Shading::Lambert;  ///< points without a normal (zero) are always drawn unlit
  float ambient = 0.3f;
  Rgb defaultColor = {200, 200, 200};  ///< used when the cloud has no colours
  /// Level of detail: draw at most this many points, an even subsample (every k-th in the cloud's order,
  /// k a power of two up to 32, along a space-filling curve) with splats sqrt(k) times wider so the surface stays
  /// closed; 0 = all. Viewers use it while the view moves: a software renderer spends most of a frame setting up each
  /// point.
  std::size_t maxPoints = 0;
  /// Leave out points whose normal faces away from the eye (points without a normal are kept). Halves what
  /// a closed surface costs to draw; viewers use it while the view moves, and draw every point at rest.
  bool cullBackFacing = false;
  /// Points flagged by PointCloudDrawable::setHighlight() are drawn 70 % this colour.
  Rgb highlightColor = {255, 60, 200};
};

class PointCloudDrawable {
 public:
  /// Uploads the finite points (positions, normals if cloud.hasNormals, colours if cloud.hasColors).
  static Expected<PointCloudDrawable> create(const Cloud& cloud);

  PointCloudDrawable(PointCloudDrawable&&) noexcept;
  PointCloudDrawable& operator=(PointCloudDrawable&&) noexcept;
  ~PointCloudDrawable();

  std::size_t pointCount() const;
  /// About the distance between neighbouring points (the median step along a space-filling curve through
  /// them), in the cloud's units; 0 for fewer than two points.
  float pointSpacing() const;
  /// Flags points as selected (one flag per point of the cloud given to create(), non-zero: selected); an
  /// empty span clears every flag. The flags stay until the next call.
  Expected<void> setHighlight(std::span<const std::uint8_t> selected);
  /// How many points draw() draws with this style (all, or the level of detail's subsample).
  std::size_t pointsDrawn(const PointStyle& style) const;
  void setModelMatrix(const Eigen::Matrix4f& model);
  /// Draws into the bound framebuffer (depth test on); returns the GL error if one occurred.
  Expected<void> draw(const ViewParams& view, const PointStyle& style = {}) const;

 private:
  struct Impl;
  explicit PointCloudDrawable(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

struct MeshStyle {
  Shading shading = Shading::Lambert;
  float ambient = 0.3f;
  bool useTexture = true;              ///< texture when the mesh has one and UVs
  Rgb defaultColor = {200, 200, 200};  ///< when there is neither texture nor vertex colours
  /// Skip the faces turned away from the camera where that cannot change the image: the mesh is closed
  /// (MeshDrawable::closed()) and lies wholly in front of the near plane. Runs of triangles that face
  /// away as a whole are not even submitted. Halves the work or more for dense heads. Assumes that the
  /// surface does not pass through itself; turn off to draw every face.
  bool cullHiddenFaces = true;
};

class MeshDrawable {
 public:
  /// Uploads vertices, normals (without them, faceted normals are derived per pixel), vertex colours,
  /// UVs and the texture (mipmapped). UVs follow glTF: v = 0 at the texture's top row.
  static Expected<MeshDrawable> create(const TriangleMesh& mesh);

  MeshDrawable(MeshDrawable&&) noexcept;
  MeshDrawable& operator=(MeshDrawable&&) noexcept;
  ~MeshDrawable();

  std::size_t triangleCount() const;
  /// Whether the triangles form closed, consistently oriented surfaces (coincident vertices, e.g. at
  /// texture seams, joined): every edge is shared by two triangles that run through it in opposite
  /// directions.
  bool closed() const;
  void setModelMatrix(const Eigen::Matrix4f& model);
  Expected<void> draw(const ViewParams& view, const MeshStyle& style = {}) const;

 private:
  struct Impl;
  explicit MeshDrawable(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::render
