#pragma once
// Triangle meshes (assets: the built-in head, the Lee Perry-Smith scan, glTF/OBJ/PLY files).
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/image.hpp"

namespace skinlaser {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  ///< per vertex, unit; empty if the file had none
  std::vector<Eigen::Vector2f> uvs;      ///< per vertex, glTF convention (v = 0 at the image top row)
  std::vector<Rgb> colors;               ///< per vertex, empty if none
  std::vector<std::array<std::uint32_t, 3>> triangles;
  Image8 texture;  ///< diffuse/base-colour texture (RGB), empty if none

  bool hasNormals() const { return !normals.empty() && normals.size() == vertices.size(); }
  bool hasUvs() const { return !uvs.empty() && uvs.size() == vertices.size(); }
  bool hasColors() const { return !colors.empty() && colors.size() == vertices.size(); }
  bool hasTexture() const { return !texture.empty(); }
};

struct MeshLoadOptions {
  /// Texture image to use instead of (or where the file has no) material texture.
  std::string texturePath;
  /// Flip texture coordinates vertically (v -> 1 - v), for files whose UVs follow the OpenGL
  /// convention (v = 0 at the bottom row) despite their format, e.g. the Lee Perry-Smith GLB.
  bool flipV = false;
};

/// Loads glTF/GLB, OBJ (+MTL), PLY and other formats assimp reads; all meshes of the scene are
/// merged with their node transforms applied. Textures (embedded or beside the file) are loaded.
Expected<TriangleMesh> loadMesh(const std::string& path, const MeshLoadOptions& options = {});

/// Writes a GLB (glTF 2.0 binary) with positions, normals, UVs and the texture as embedded PNG.
Expected<void> writeGlb(const std::string& path, const TriangleMesh& mesh);

/// Recomputes area-weighted vertex normals from the triangles.
void computeVertexNormals(TriangleMesh& mesh);

/// Applies a uniform scale then a rigid transform (vertices and normals).
void transformMesh(TriangleMesh& mesh, double scale, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

/// Colour at texture coordinate uv (bilinear, clamped); falls back to vertex colour or grey.
Rgb sampleTexture(const Image8& texture, const Eigen::Vector2f& uv);

struct MeshSamplingParams {
  double density = 4.0e6;  ///< points per square metre of surface (4e6 = one per 0.5 mm x 0.5 mm)
  std::uint32_t seed = 1;  ///< deterministic sampling
};

/// Samples points uniformly over the surface (area-weighted triangles, uniform barycentrics) with
/// interpolated normals (or face normals) and colour from texture, vertex colours or grey.
Expected<Cloud> sampleMesh(const TriangleMesh& mesh, const MeshSamplingParams& params);

/// Total surface area, m^2 (in the mesh's units squared).
double surfaceArea(const TriangleMesh& mesh);

}  // namespace skinlaser
