#include "pipeline/json_geometry.hpp"

#include <Eigen/LU>
#include <cmath>

namespace skinlaser {

using nlohmann::json;

namespace {

bool finiteNumber(const json& j, double& out) {
  if (!j.is_number()) return false;
  out = j.get<double>();
  return std::isfinite(out);
}

}  // namespace

json poseToJson(const Pose& T) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) {
    json row = json::array();
    for (int c = 0; c < 4; ++c) row.push_back(T.matrix()(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

Expected<Pose> poseFromJson(const json& j) {
  auto bad = [](const std::string& what) { return makeError(ErrorCode::FileCorrupt, what); };
  if (!j.is_array() || j.size() != 4) return bad("the pose must be a 4x4 array of rows");
  Eigen::Matrix4d m;
  for (std::size_t r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) return bad("the pose must be a 4x4 array of rows");
    for (std::size_t c = 0; c < 4; ++c) {
      if (!finiteNumber(j[r][c], m(static_cast<int>(r), static_cast<int>(c)))) {
        return bad("the pose holds a value that is not a finite number");
      }
    }
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-5 || std::abs(R.determinant() - 1.0) > 1e-5 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 0) {
    return bad("the pose is not a rigid transform");
  }
  Pose T;
  T.matrix() = m;
  return T;
}

json intrinsicsToJson(const CameraIntrinsics& K) {
  return {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}};
}

Expected<CameraIntrinsics> intrinsicsFromJson(const json& j) {
  auto bad = [](const std::string& what) { return makeError(ErrorCode::FileCorrupt, "intrinsics: " + what); };
  if (!j.is_object()) return bad("not an object");
  CameraIntrinsics K;
  for (const auto& [name, value] : {std::pair{"width", &K.width}, std::pair{"height", &K.height}}) {
    const auto it = j.find(name);
    if (it == j.end() || !it->is_number_integer()) return bad(std::string(name) + " must be an integer");
    *value = it->get<int>();
  }
  for (const auto& [name, value] :
       {std::pair{"fx", &K.fx}, std::pair{"fy", &K.fy}, std::pair{"cx", &K.cx}, std::pair{"cy", &K.cy}}) {
    const auto it = j.find(name);
    if (it == j.end() || !finiteNumber(*it, *value)) return bad(std::string(name) + " must be a finite number");
  }
  if (!K.valid()) return bad("sizes and focal lengths must be positive");
  return K;
}

}  // namespace skinlaser
