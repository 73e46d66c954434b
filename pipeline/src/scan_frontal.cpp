#include "pipeline/scan_frontal.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pipeline/cloud_io.hpp"
#include "pipeline/json_geometry.hpp"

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
  auto K = intrinsicsFromJson(f.value("intrinsics", json()));
  if (!K) return bad(file, "frontal." + K.error().message);
  out.intrinsics = *K;
  auto T = poseFromJson(f.value("T_B_C", json()));
  if (!T) return bad(file, "frontal.T_B_C: " + T.error().message);
  out.T_B_C = *T;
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
  json l = json::array();
  for (const Eigen::Vector2d& p : frontal.landmarks) l.push_back({p.x(), p.y()});
  root["frontal"] = {
      {"intrinsics", intrinsicsToJson(frontal.intrinsics)}, {"T_B_C", poseToJson(frontal.T_B_C)}, {"landmarks", l}};
  return writeFileAtomic(file.string(), root.dump(1) + "\n");
}

}  // namespace skinlaser
