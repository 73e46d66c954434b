#pragma once
// The built-in head as the simulated cell seats it (T_B_H), sampled uniformly from its mesh, with the
// frontal view 0.4 m in front of the face and its ground-truth landmarks projected into that view.
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/cell_config.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/mesh.hpp"

namespace skinlaser::test {

inline constexpr double kSeatedHeadDensity = 1.2e6;  ///< points per m^2 sampled from the mesh

struct SeatedHead {
  std::vector<SurfacePoint> points;  ///< in B
  FrontalView view;
  Landmarks2d landmarks{};
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();
};

/// Throws (a test failure) when the asset cannot be read.
inline SeatedHead makeSeatedHead(double density = kSeatedHeadDensity) {
  SeatedHead out;
  const CellConfig config = defaultCellConfig();
  auto mesh = loadMesh(std::string(LASER_ASSET_DIR) + "/builtin_head.glb");
  if (!mesh) throw std::runtime_error(mesh.error().message);
  MeshSamplingParams sp;
  sp.density = density;
  auto cloud = sampleMesh(*mesh, sp);
  if (!cloud) throw std::runtime_error(cloud.error().message);
  const Pose& T_B_H = config.sim.T_B_H;
  for (SurfacePoint p : cloud->points) {
    p.x = (T_B_H * p.x.cast<double>()).cast<float>();
    p.n = (T_B_H.linear() * p.n.cast<double>()).cast<float>();
    out.points.push_back(p);
  }
  Eigen::Matrix3d R;  // looking along -z of the head frame, image y down
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(1) = -Eigen::Vector3d::UnitY();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  out.view.T_W_C = T_B_H * makePose(R, {0.0, 0.0, 0.4});
  out.camera = out.view.T_W_C.translation();
  std::ifstream f(std::string(LASER_ASSET_DIR) + "/builtin_head_landmarks.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  const Pose T_C_B = out.view.T_W_C.inverse();
  for (std::size_t i = 0; i < 68; ++i) {
    const Eigen::Vector3d l(j["landmarks"][i][0].get<double>(), j["landmarks"][i][1].get<double>(),
                            j["landmarks"][i][2].get<double>());
    out.landmarks[i] = out.view.intrinsics.project(T_C_B * (T_B_H * l));
  }
  return out;
}

}  // namespace skinlaser::test
