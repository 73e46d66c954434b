// glTF 2.0 binary (GLB) writer: one mesh, one primitive, optional embedded PNG base-colour texture.
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/mesh.hpp"

namespace skinlaser {

namespace {

constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

struct BinBuilder {
  std::vector<std::uint8_t> bytes;
  nlohmann::json views = nlohmann::json::array();

  int add(const void* data, std::size_t size, int target) {
    while (bytes.size() % 4 != 0) bytes.push_back(0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", size}};
    if (target != 0) view["target"] = target;
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + size);
    views.push_back(view);
    return static_cast<int>(views.size()) - 1;
  }
};

void appendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

}  // namespace

Expected<void> writeGlb(const std::string& path, const TriangleMesh& mesh) {
  if (mesh.vertices.empty() || mesh.triangles.empty())
    return makeError(ErrorCode::InvalidArgument, path + ": refusing to write an empty mesh");
  BinBuilder bin;
  nlohmann::json accessors = nlohmann::json::array();
  nlohmann::json attributes;
  const auto n = mesh.vertices.size();

  Eigen::Vector3f lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  auto addVec = [&](const float* data, int components, const char* type, const char* name, bool withBounds) {
    const int view = bin.add(data, n * components * sizeof(float), kArrayBuffer);
    nlohmann::json acc = {{"bufferView", view}, {"componentType", kFloat}, {"count", n}, {"type", type}};
    if (withBounds) {
      acc["min"] = {lo.x(), lo.y(), lo.z()};
      acc["max"] = {hi.x(), hi.y(), hi.z()};
    }
    accessors.push_back(acc);
    attributes[name] = accessors.size() - 1;
  };
  addVec(mesh.vertices[0].data(), 3, "VEC3", "POSITION", true);
  if (mesh.hasNormals()) addVec(mesh.normals[0].data(), 3, "VEC3", "NORMAL", false);
  if (mesh.hasUvs()) addVec(mesh.uvs[0].data(), 2, "VEC2", "TEXCOORD_0", false);
  std::vector<float> colors;
  if (mesh.hasColors()) {
    colors.reserve(n * 3);
    for (const auto& c : mesh.colors)
      for (int ch = 0; ch < 3; ++ch) colors.push_back(c[ch] / 255.0f);
    addVec(colors.data(), 3, "VEC3", "COLOR_0", false);
  }
  const int indexView =
      bin.add(mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(std::uint32_t), kElementArrayBuffer);
  accessors.push_back({{"bufferView", indexView},
                       {"componentType", kUnsignedInt},
                       {"count", mesh.triangles.size() * 3},
                       {"type", "SCALAR"}});
  const auto indexAccessor = accessors.size() - 1;

  nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "skinlaser"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
  };
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", indexAccessor}, {"mode", 4}, {"material", 0}};
  nlohmann::json material = {{"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}};
  if (mesh.hasTexture() && mesh.hasUvs()) {
    const int type = mesh.texture.channels == 1 ? CV_8UC1 : mesh.texture.channels == 3 ? CV_8UC3 : CV_8UC4;
    cv::Mat src(mesh.texture.height, mesh.texture.width, type, const_cast<std::uint8_t*>(mesh.texture.data.data()));
    cv::Mat bgr;
    if (mesh.texture.channels == 3) {
      cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
    } else if (mesh.texture.channels == 4) {
      cv::cvtColor(src, bgr, cv::COLOR_RGBA2BGRA);
    } else {
      bgr = src;
    }
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", bgr, png)) return makeError(ErrorCode::Io, path + ": cannot encode the texture as PNG");
    const int imageView = bin.add(png.data(), png.size(), 0);
    gltf["images"] = {{{"bufferView", imageView}, {"mimeType", "image/png"}}};
    gltf["samplers"] = {{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}};
    gltf["textures"] = {{{"source", 0}, {"sampler", 0}}};
    material["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  }
  gltf["meshes"] = {{{"primitives", {primitive}}}};
  gltf["materials"] = {material};
  gltf["accessors"] = accessors;
  gltf["bufferViews"] = bin.views;
  while (bin.bytes.size() % 4 != 0) bin.bytes.push_back(0);
  gltf["buffers"] = {{{"byteLength", bin.bytes.size()}}};

  std::string json = gltf.dump();
  while (json.size() % 4 != 0) json.push_back(' ');
  std::vector<std::uint8_t> out;
  const std::size_t total = 12 + 8 + json.size() + 8 + bin.bytes.size();
  appendU32(out, 0x46546C67u);  // "glTF"
  appendU32(out, 2);
  appendU32(out, static_cast<std::uint32_t>(total));
  appendU32(out, static_cast<std::uint32_t>(json.size()));
  appendU32(out, 0x4E4F534Au);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  appendU32(out, static_cast<std::uint32_t>(bin.bytes.size()));
  appendU32(out, 0x004E4942u);  // "BIN\0"
  out.insert(out.end(), bin.bytes.begin(), bin.bytes.end());

  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return makeError(ErrorCode::Io, path + ": cannot open for writing");
  f.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
  if (!f) return makeError(ErrorCode::Io, path + ": write failed");
  return {};
}

}  // namespace skinlaser
