// Mesh import through assimp: the only translation unit that includes assimp headers.
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/mesh.hpp"

namespace skinlaser {

namespace {

Image8 fromMat(const cv::Mat& bgr) {
  cv::Mat rgb;
  if (bgr.channels() == 1) {
    cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
  } else if (bgr.channels() == 4) {
    cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
  } else {
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  }
  Image8 img(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y) std::memcpy(img.at(0, y), rgb.ptr(y), std::size_t(rgb.cols) * 3);
  return img;
}

/// Finds and decodes the diffuse / base-colour texture of a material: embedded ("*0" or by name)
/// or a file relative to the mesh file.
Expected<Image8> loadMaterialTexture(const aiScene* scene, const aiMaterial* mat, const std::string& meshPath) {
  aiString texPath;
  bool found = false;
  for (aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE}) {
    if (mat->GetTextureCount(type) > 0 && mat->GetTexture(type, 0, &texPath) == AI_SUCCESS) {
      found = true;
      break;
    }
  }
  if (!found) return Image8{};
  if (const aiTexture* tex = scene->GetEmbeddedTexture(texPath.C_Str())) {
    cv::Mat decoded;
    if (tex->mHeight == 0) {
      cv::Mat buf(1, static_cast<int>(tex->mWidth), CV_8UC1, const_cast<aiTexel*>(tex->pcData));
      decoded = cv::imdecode(buf, cv::IMREAD_COLOR);
    } else {
      cv::Mat bgra(static_cast<int>(tex->mHeight), static_cast<int>(tex->mWidth), CV_8UC4,
                   const_cast<aiTexel*>(tex->pcData));  // aiTexel is b, g, r, a
      decoded = bgra.clone();
    }
    if (decoded.empty()) return makeError(ErrorCode::FileCorrupt, meshPath + ": embedded texture cannot be decoded");
    return fromMat(decoded);
  }
  std::filesystem::path file = std::filesystem::path(meshPath).parent_path() / texPath.C_Str();
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (img.empty()) {
    return makeError(ErrorCode::FileNotFound, meshPath + ": texture '" + std::string(texPath.C_Str()) + "' not found");
  }
  return fromMat(img);
}

}  // namespace

Expected<TriangleMesh> loadMesh(const std::string& path, const MeshLoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return makeError(ErrorCode::FileNotFound, path + ": no such file");
  if (std::filesystem::file_size(path, ec) == 0) return makeError(ErrorCode::FileCorrupt, path + ": empty file");

  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                                  aiProcess_FlipUVs | aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    return makeError(ErrorCode::FileCorrupt, path + ": cannot read mesh: " + importer.GetErrorString());
  }

  TriangleMesh mesh;
  bool allNormals = true, allUvs = true, allColors = true;
  const aiMesh* texturedMesh = nullptr;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    allNormals = allNormals && am->HasNormals();
    allUvs = allUvs && am->HasTextureCoords(0);
    allColors = allColors && am->HasVertexColors(0);
    if (am->HasTextureCoords(0) && (!texturedMesh || am->mNumVertices > texturedMesh->mNumVertices)) texturedMesh = am;
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D& v = am->mVertices[i];
      mesh.vertices.emplace_back(v.x, v.y, v.z);
      if (allNormals) {
        Eigen::Vector3f n(am->mNormals[i].x, am->mNormals[i].y, am->mNormals[i].z);
        const float len = n.norm();
        mesh.normals.push_back(len > 0 && std::isfinite(len) ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero());
      }
      if (allUvs) mesh.uvs.emplace_back(am->mTextureCoords[0][i].x, am->mTextureCoords[0][i].y);
      if (allColors) {
        const aiColor4D& c = am->mColors[0][i];
        auto to8 = [](float f) { return static_cast<std::uint8_t>(std::clamp(f, 0.0f, 1.0f) * 255.0f + 0.5f); };
        mesh.colors.push_back({to8(c.r), to8(c.g), to8(c.b)});
      }
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
    }
  }
  if (mesh.triangles.empty()) return makeError(ErrorCode::FileCorrupt, path + ": mesh has no triangles");
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) return makeError(ErrorCode::FileCorrupt, path + ": mesh has non-finite vertex positions");
  }
  if (options.flipV) {
    for (auto& uv : mesh.uvs) uv.y() = 1.0f - uv.y();
  }
  if (!options.texturePath.empty()) {
    cv::Mat img = cv::imread(options.texturePath, cv::IMREAD_COLOR);
    if (img.empty()) return makeError(ErrorCode::FileNotFound, options.texturePath + ": texture cannot be read");
    mesh.texture = fromMat(img);
  } else if (texturedMesh && texturedMesh->mMaterialIndex < scene->mNumMaterials) {
    auto tex = loadMaterialTexture(scene, scene->mMaterials[texturedMesh->mMaterialIndex], path);
    if (!tex) return tl::unexpected(tex.error());
    mesh.texture = std::move(*tex);
  }
  if (!mesh.hasNormals()) computeVertexNormals(mesh);
  return mesh;
}

}  // namespace skinlaser
