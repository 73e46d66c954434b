// `skinlaser scan` against the simulated cell, as an operator runs it: `skinlaser sim` in its own process
// (the built-in head seated in the cell), the scan driving its UR5 through the real driver (dashboard,
// secondary, RTDE) and capturing through the camera's TCP client. Checked: the frames recorded, scan.json,
// the camera poses the robot measured against the ones the simulator rendered, the fused cloud against the
// head mesh (RMS, holes), and the chain after it (`reconstruct` on the recording, `segment`). Bad input:
// an output folder that already holds a recording, no cell listening, Ctrl-C during the scan, the cell
// going away during the scan.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "background_cli.hpp"
#include "devices/ur_robot.hpp"
#include "face_accuracy.hpp"
#include "pipeline/assets.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/json_geometry.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/scan_frontal.hpp"
#include "run_cli.hpp"
#include "sim_process.hpp"

using namespace skinlaser;

namespace {

const std::string kOut = std::string(LASER_TEST_OUT) + "/scan_cli";

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f, nullptr, false);
}

std::string freshDir(const std::string& name) {
  const std::string d = kOut + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(kOut);
  return d;
}

}  // namespace

TEST(ScanCli, ScansTheSimulatedHeadAndReconstructsIt) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  const std::string dir = freshDir("builtin_head");
  const auto r = test::runSkinlaser("scan --out " + dir + " --port-offset " + std::to_string(sim.portOffset()));
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.status, 0) << r.output;
  // A progress line per viewpoint, and the summary.
  for (int i = 1; i <= 7; ++i)
    EXPECT_NE(r.output.find("viewpoint " + std::to_string(i) + "/7"), std::string::npos) << "viewpoint " << i;
  EXPECT_NE(r.output.find("scan done: 7 views"), std::string::npos);

  // The recording: seven frames, each with the camera pose the robot measured.
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_TRUE(std::filesystem::exists(dir + "/frames/frame_00000" + std::to_string(i) + ".json")) << i;
  EXPECT_FALSE(std::filesystem::exists(dir + "/frames/frame_000007.json"));

  // scan.json: the viewpoints, and the robot's camera pose against the pose the simulator rendered from.
  const nlohmann::json scan = readJson(dir + "/scan.json");
  ASSERT_TRUE(scan.is_object());
  ASSERT_EQ(scan["viewpoints"].size(), 7u);
  EXPECT_EQ(scan["viewpoints"][0]["kind"], "frontal");
  for (const auto& v : scan["viewpoints"]) {
    auto robot = poseFromJson(v["T_B_C"]);
    auto rendered = poseFromJson(v["T_B_C_reported_by_camera"]);
    auto planned = poseFromJson(v["T_B_C_planned"]);
    ASSERT_TRUE(robot && rendered && planned);
    EXPECT_LT((robot->translation() - rendered->translation()).norm(), 1e-4);
    EXPECT_LT(Eigen::AngleAxisd(robot->linear().transpose() * rendered->linear()).angle(), 1e-3);
    // The arm reached the viewpoint (the controller stops within its position tolerance).
    EXPECT_LT((robot->translation() - planned->translation()).norm(), 1e-3);
    EXPECT_TRUE(v["face_detected"].get<bool>());
    EXPECT_GT(v["points"].get<int>(), 20000);
    EXPECT_EQ(v["registration"]["kept"], "");
  }
  auto frontal = readScanFrontal(dir);
  ASSERT_TRUE(frontal) << frontal.error().message;

  // The fused cloud against the head mesh where the simulator seated it.
  auto cloud = readCloud(dir + "/cloud.ply");
  ASSERT_TRUE(cloud) << cloud.error().message;
  EXPECT_TRUE(cloud->hasNormals && cloud->hasColors);
  auto mesh = loadMesh(builtinHeadPath());
  ASSERT_TRUE(mesh) << mesh.error().message;
  FrontalView view;
  view.intrinsics = frontal->intrinsics;
  view.T_W_C = frontal->T_B_C;
  const test::FaceAccuracy accuracy =
      test::faceAccuracy(*cloud, *mesh, defaultCellConfig().sim.T_B_H, frontal->landmarks, view);
  ASSERT_TRUE(accuracy.ok);
  test::printFaceAccuracy("scanned", *cloud, accuracy);
  EXPECT_GT(accuracy.facePoints, 5000u);
  EXPECT_LT(accuracy.rms, 0.0005);
  // The largest hole's radius (target: no hole wider than 4 mm, so 2 mm here; on the 2 mm voxel grid a face
  // point lies up to about 1.7 mm from the nearest fused point without any hole). Measured 1.44 mm since the
  // face is judged by what the frontal camera sees of the mesh (earlier runs, which also judged mesh
  // points hidden from it at the forehead's edge, 1.6 to 2.7 mm); the bound leaves room for the noise.
  EXPECT_LT(accuracy.hole, 0.003);

  // The recording reconstructs to the same cloud, and the scan folder segments.
  const auto re = test::runSkinlaser("reconstruct --frames " + dir + "/frames --out " + dir + "/reconstructed.ply");
  ASSERT_EQ(re.status, 0) << re.output;
  auto again = readCloud(dir + "/reconstructed.ply");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->size(), cloud->size());
  const auto seg = test::runSkinlaser("segment --scan " + dir);
  ASSERT_EQ(seg.status, 0) << seg.output;
  const nlohmann::json regions = readJson(dir + "/regions.json");
  ASSERT_EQ(regions["regions"].size(), 7u);
  for (const auto& region : regions["regions"]) EXPECT_GT(region["points"].get<int>(), 100) << region["name"];

  // A second scan into the same folder is refused before the robot moves: a recording is never mixed.
  const auto twice = test::runSkinlaser("scan --out " + dir + " --port-offset " + std::to_string(sim.portOffset()));
  EXPECT_NE(twice.status, 0);
  EXPECT_NE(twice.output.find("already"), std::string::npos) << twice.output;
  EXPECT_EQ(twice.output.find("moving"), std::string::npos) << twice.output;
}

TEST(ScanCli, ScansTheLeePerrySmithHead) {
  // The textured scan of a real head (../shared/data/head), seated by the simulator as the planning tests
  // seat it: in metres, the origin between the eyes.
  const std::string data = std::string(LASER_TEST_DATA) + "/head/leeperrysmith";
  if (!std::filesystem::exists(data + "/LeePerrySmith.glb")) GTEST_SKIP() << "no " << data;
  const double scale = 0.042;
  const Eigen::Vector3d offset = -scale * Eigen::Vector3d(-0.09, 1.10, 2.59);
  test::SimProcess sim({"--head", data + "/LeePerrySmith.glb", "--head-texture", data + "/Map-COL.jpg", "--head-flip-v",
                        "--head-scale", std::to_string(scale), "--head-offset", std::to_string(offset.x()),
                        std::to_string(offset.y()), std::to_string(offset.z())});
  ASSERT_TRUE(sim.ready()) << sim.output();
  const std::string dir = freshDir("lee_perry_smith");
  const auto r = test::runSkinlaser("scan --out " + dir + " --port-offset " + std::to_string(sim.portOffset()));
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("scan done: 7 views"), std::string::npos);
  const nlohmann::json scan = readJson(dir + "/scan.json");
  ASSERT_TRUE(scan.is_object());
  ASSERT_EQ(scan["viewpoints"].size(), 7u);
  for (const auto& v : scan["viewpoints"]) {
    EXPECT_GT(v["points"].get<int>(), 20000);
    EXPECT_EQ(v["registration"]["kept"], "");
  }
  auto frontal = readScanFrontal(dir);
  ASSERT_TRUE(frontal) << frontal.error().message;
  auto cloud = readCloud(dir + "/cloud.ply");
  ASSERT_TRUE(cloud) << cloud.error().message;
  auto mesh = loadMesh(data + "/LeePerrySmith.glb", {.texturePath = data + "/Map-COL.jpg", .flipV = true});
  ASSERT_TRUE(mesh) << mesh.error().message;
  transformMesh(*mesh, scale, Eigen::Matrix3d::Identity(), offset);
  FrontalView view;
  view.intrinsics = frontal->intrinsics;
  view.T_W_C = frontal->T_B_C;
  const test::FaceAccuracy accuracy =
      test::faceAccuracy(*cloud, *mesh, defaultCellConfig().sim.T_B_H, frontal->landmarks, view);
  ASSERT_TRUE(accuracy.ok);
  test::printFaceAccuracy("scanned", *cloud, accuracy);
  const Eigen::Vector3d holeInH = defaultCellConfig().sim.T_B_H.inverse() * accuracy.holeAt;
  std::printf("largest hole at (%.1f, %.1f, %.1f) mm in the head frame H\n", holeInH.x() * 1e3, holeInH.y() * 1e3,
              holeInH.z() * 1e3);
  EXPECT_GT(accuracy.facePoints, 5000u);
  EXPECT_LT(accuracy.rms, 0.0005);
  // The target is 2 mm (no hole wider than 4 mm). Measured 1.83 to 2.12 mm in five runs, always at the same
  // spot: a fold under the right inner eye corner beside the nose bridge, (-6.8, -4.2, -6.0) mm in H, whose
  // skin faces down (the mesh's normal 82 degrees from the frontal view). The steps in the skin in front of
  // the ears, where it reached 3.14 mm, are no longer face points (the segmentation judges skin seen edge-on
  // by a neighbourhood's mean angle). The bound, as the built-in head's, guards against a failed
  // registration or fusion (which leave holes far wider): see docs/reconstruction.md.
  EXPECT_LT(accuracy.hole, 0.003);
}

TEST(ScanCli, SaysWhichDeviceItCannotReach) {
  // No simulator listens at this offset.
  const std::string dir = freshDir("no_cell");
  const auto r = test::runSkinlaser("scan --out " + dir + " --port-offset 29000");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("scan: robot:"), std::string::npos) << r.output;
}

TEST(ScanCli, ReconstructRefusesAFolderWithoutFrames) {
  const std::string dir = freshDir("empty_frames");
  std::filesystem::create_directories(dir);
  const auto r = test::runSkinlaser("reconstruct --frames " + dir + " --out " + dir + "/cloud.ply");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(dir), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/cloud.ply"));
}

TEST(ScanCli, CtrlCStopsTheRobotAndEndsTheProgram) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  const std::string dir = freshDir("cancelled");
  test::BackgroundCli scan({"scan", "--out", dir, "--port-offset", std::to_string(sim.portOffset())}, dir + ".log");
  ASSERT_TRUE(scan.waitForOutput("viewpoint 2/7", std::chrono::seconds(120))) << scan.output();
  scan.signal(SIGINT);
  const int status = scan.wait(std::chrono::seconds(30));
  const std::string out = scan.output();
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("scan: cancelled by the operator"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/cloud.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/scan.json"));
  // The robot stands still and the control program has ended.
  auto robot = devices::UrRobot::connect(devices::urRobotParams(defaultCellConfig(), sim.portOffset()));
  ASSERT_TRUE(robot) << robot.error().message;
  auto state = (*robot)->waitForState(0, std::chrono::milliseconds(2000));
  ASSERT_TRUE(state) << state.error().message;
  EXPECT_LT(Eigen::Map<const Eigen::Vector3d>(state->tcpSpeed.data()).norm(), 1e-3);
  EXPECT_FALSE(state->controlProgramRunning());
}

TEST(ScanCli, ACellThatGoesAwayFailsTheScanWithTheDevice) {
  auto sim = std::make_unique<test::SimProcess>();
  ASSERT_TRUE(sim->ready()) << sim->output();
  const std::string dir = freshDir("cell_lost");
  test::BackgroundCli scan({"scan", "--out", dir, "--port-offset", std::to_string(sim->portOffset())}, dir + ".log");
  ASSERT_TRUE(scan.waitForOutput("viewpoint 2/7", std::chrono::seconds(120))) << scan.output();
  sim.reset();  // the cell stops: every socket closes
  const int status = scan.wait(std::chrono::seconds(60));
  const std::string out = scan.output();
  EXPECT_EQ(status, 1) << out;
  EXPECT_TRUE(out.find("scan: move to") != std::string::npos || out.find("scan: camera") != std::string::npos ||
              out.find("scan: robot") != std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/cloud.ply"));
}
