#include "pipeline/scan_frontal.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pipeline/cloud_io.hpp"

namespace skinlaser {

namespace {

using nlohmann::json;

tl::unexpected<Error> bad(const std::string& file, const std::string& what) {
  return makeError(ErrorCode::FileCorrupt, "scan '" + file + "': " + what);
}

bool number(const json& j, double& out) {
  if (!j.is_number()) return false;
  out = j.get<double>();
  return std::isfinite(out);
}

}  // namespace

Expected<ScanFrontal> readScanFrontal(const std::string& dir) {
  const std::string file = (std::filesystem::path(dir) / "scan.json").string();
  auto bytes = detail::readFileBytes(file);
  if (!bytes) return tl::unexpected(bytes.error());
  const json root = json::parse(*bytes, nullptr, false);
  if (root.is_discarded() || !root.is_object()) return bad(file, "not a JSON object");
  if (!root.contains("frontal") || !root["frontal"].is_object()) {
    return bad(file, "no \"frontal\" view (the scan did not record where the face was seen from the front)");
  }
  const json& f = root["frontal"];
  ScanFrontal out;
  const json& k = f.value("intrinsics", json());
  if (!k.is_object() || !k.contains("width") || !k["width"].is_number_integer() || !k.contains("height") ||
      !k["height"].is_number_integer()) {
    return bad(file, "frontal.intrinsics needs integer width and height");
  }
  out.intrinsics.width = k["width"].get<int>();
  out.intrinsics.height = k["height"].get<int>();
  for (const char* name : {"fx", "fy", "cx", "cy"}) {
    double v = 0;
    if (!k.contains(name) || !number(k[name], v))
      return bad(file, std::string("frontal.intrinsics.") + name + " is not a number");
    (name[0] == 'f' ? (name[1] == 'x' ? out.intrinsics.fx : out.intrinsics.fy)
                    : (name[1] == 'x' ? out.intrinsics.cx : out.intrinsics.cy)) = v;
  }
  if (out.intrinsics.width <= 0 || out.intrinsics.height <= 0 || out.intrinsics.fx <= 0 || out.intrinsics.fy <= 0) {
    return bad(file, "frontal.intrinsics: sizes and focal lengths must be positive");
  }
  const json& T = f.value("T_B_C", json());
  if (!T.is_array() || T.size() != 4) return bad(file, "frontal.T_B_C must be a 4x4 array");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!T[static_cast<std::size_t>(r)].is_array() || T[static_cast<std::size_t>(r)].size() != 4) {
      return bad(file, "frontal.T_B_C must be a 4x4 array");
    }
    for (int c = 0; c < 4; ++c) {
      if (!number(T[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)], m(r, c))) {
        return bad(file, "frontal.T_B_C holds a value that is not a number");
      }
    }
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    return bad(file, "frontal.T_B_C is not a rigid transform");
  }
  out.T_B_C = makePose(R, m.topRightCorner<3, 1>());
  const json& l = f.value("landmarks", json());
  if (!l.is_array() || l.size() != 68)
    return bad(file, "frontal.landmarks must hold the 68 [u, v] points of dlib's model");
  for (std::size_t i = 0; i < 68; ++i) {
    if (!l[i].is_array() || l[i].size() != 2 || !number(l[i][0], out.landmarks[i].x()) ||
        !number(l[i][1], out.landmarks[i].y())) {
      return bad(file, "frontal.landmarks[" + std::to_string(i) + "] is not [u, v]");
    }
  }
  return out;
}

Expected<void> writeScanFrontal(const std::string& dir, const ScanFrontal& frontal) {
  const std::filesystem::path file = std::filesystem::path(dir) / "scan.json";
  json root = json::object();
  if (std::filesystem::exists(file)) {
    auto bytes = detail::readFileBytes(file.string());
    if (bytes) {
      json old = json::parse(*bytes, nullptr, false);
      if (!old.is_discarded() && old.is_object()) root = std::move(old);
    }
  }
  root["format"] = "skinlaser-scan";
  root["version"] = 1;
  const CameraIntrinsics& k = frontal.intrinsics;
  json T = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(frontal.T_B_C.matrix()(r, c));
    T.push_back(row);
  }
  json l = json::array();
  for (const Eigen::Vector2d& p : frontal.landmarks) l.push_back({p.x(), p.y()});
  root["frontal"] = {
      {"intrinsics",
       {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
      {"T_B_C", T},
      {"landmarks", l}};
  return writeFileAtomic(file.string(), root.dump(1) + "\n");
}

}  // namespace skinlaser
