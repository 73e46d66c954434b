// `skinlaser segment` and `skinlaser plan` as a user runs them: a scan folder of the built-in head seated
// in the cell (cloud.ply + scan.json with its frontal view), segmented into segments.ply / regions.json,
// planned into plan.json; a flat patch planned as one custom region; bad input refused with a reason.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/cell_config.hpp"
#include "pipeline/cell_plan_params.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/image.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/scan_frontal.hpp"
#include "pipeline/tool_pose.hpp"
#include "pipeline/ur_pose.hpp"
#include "run_cli.hpp"
#include "seated_head.hpp"
#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

using skinlaser::test::RunResult;

RunResult run(const std::string& args) {
  return skinlaser::test::runSkinlaser(args);
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f, nullptr, false);
}

const std::string kOut = std::string(LASER_TEST_OUT) + "/plan_cli";

/// A scan folder of the seated built-in head, one per test (ctest runs the tests in parallel processes).
const std::string& scanDir() {
  static const std::string dir = [] {
    const std::string d = kOut + "/scan_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    const test::SeatedHead head = test::makeSeatedHead();
    Cloud cloud;
    cloud.points = head.points;
    cloud.hasNormals = true;
    EXPECT_TRUE(writeCloud(d + "/cloud.ply", cloud));
    ScanFrontal frontal;
    frontal.intrinsics = head.view.intrinsics;
    frontal.T_B_C = head.view.T_W_C;
    frontal.landmarks = head.landmarks;
    EXPECT_TRUE(writeScanFrontal(d, frontal));
    return d;
  }();
  return dir;
}

}  // namespace

TEST(PlanCli, SegmentsAScanAndPlansTwoRegions) {
  const RunResult seg = run("segment --scan " + scanDir());
  ASSERT_EQ(seg.status, 0) << seg.output;
  auto segments = readCloud(scanDir() + "/segments.ply");
  ASSERT_TRUE(segments) << segments.error().message;
  ASSERT_EQ(segments->labels.size(), segments->points.size());
  std::array<std::size_t, 9> counts{};
  for (std::int32_t l : segments->labels) {
    ASSERT_GE(l, 0);
    ASSERT_LE(l, 7);
    ++counts[static_cast<std::size_t>(l)];
  }
  const nlohmann::json regions = readJson(scanDir() + "/regions.json");
  ASSERT_FALSE(regions.is_discarded());
  ASSERT_EQ(regions["regions"].size(), 7u);
  for (const auto& r : regions["regions"]) {
    const auto label = r["label"].get<std::size_t>();
    EXPECT_EQ(r["points"].get<std::size_t>(), counts[label]) << r["name"];
    EXPECT_GT(counts[label], 500u) << r["name"];
    EXPECT_TRUE(r["error"].is_null()) << r["name"];
  }

  const std::string planPath = kOut + "/plan.json";
  const RunResult plan = run("plan --scan " + scanDir() +
                             " --regions forehead,nose --pattern hex --spot-mm 4 --rate-hz 8 --out " + planPath);
  ASSERT_EQ(plan.status, 0) << plan.output;
  EXPECT_NE(plan.output.find("forehead"), std::string::npos) << plan.output;
  const nlohmann::json j = readJson(planPath);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["format"], "skinlaser-plan");
  EXPECT_EQ(j["pattern"], "hex");
  EXPECT_NEAR(j["spot_diameter"].get<double>(), 0.004, 1e-12);
  EXPECT_NEAR(j["max_tool_speed"].get<double>(), 0.032, 1e-12);
  ASSERT_EQ(j["regions"].size(), 2u);
  EXPECT_EQ(j["regions"][0]["name"], "forehead");
  EXPECT_EQ(j["regions"][1]["name"], "nose");
  const Pose T_E_L = defaultCellConfig().endEffector.T_E_L;
  for (const auto& r : j["regions"]) {
    EXPECT_TRUE(r["error"].is_null());
    EXPECT_GT(r["coverage"]["phi"].get<double>(), 0.6) << r["name"];
    EXPECT_LT(r["coverage"]["overlap"].get<double>(), 1e-4) << r["name"];
    ASSERT_GT(r["shots"].size(), 50u) << r["name"];
    EXPECT_EQ(r["waypoints"].size(), r["shots"].size());
    EXPECT_EQ(r["shot_count"].get<std::size_t>(), r["shots"].size());
    for (const auto& s : r["shots"]) {
      const Eigen::Vector3d x(s["position"][0], s["position"][1], s["position"][2]);
      const Eigen::Vector3d n(s["normal"][0], s["normal"][1], s["normal"][2]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-9);
      UrPose ur;
      for (std::size_t k = 0; k < 6; ++k) ur.v[k] = s["ur_pose"][k].get<double>();
      const Pose T_B_L = fromUrPose(ur) * T_E_L;  // the laser's focus sits on the shot, beam into the skin
      EXPECT_LT((T_B_L.translation() - x).norm(), 1e-6);
      EXPECT_LT(T_B_L.linear().col(2).dot(n), -std::cos(s["beam_tilt"].get<double>()) + 1e-9);
      EXPECT_EQ(s["joints"].size(), 6u);
    }
  }

  // The plan reads back as it was written, and renders over the regions.
  auto read = readPlanJson(planPath);
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->plan.regions.size(), 2u);
  EXPECT_EQ(read->plan.regions[0].region, FaceRegion::Forehead);
  EXPECT_NEAR(read->info.spotDiameter, 0.004, 1e-12);
  EXPECT_NEAR(read->info.repetitionRate, 8.0, 1e-12);
  for (std::size_t ri = 0; ri < 2; ++ri) {
    const auto& shots = j["regions"][ri]["shots"];
    ASSERT_EQ(read->plan.regions[ri].shots.size(), shots.size());
    for (std::size_t k = 0; k < shots.size(); ++k) {
      const PlannedShot& shot = read->plan.regions[ri].shots[k];
      for (int a = 0; a < 3; ++a) EXPECT_EQ(shot.position[a], shots[k]["position"][a].get<double>());
      EXPECT_TRUE(shot.joints.has_value());
      EXPECT_LT((shot.pose.T_B_E.translation() - shot.pose.ur.position()).norm(), 1e-12);
    }
  }
  // The tool is turned about its beam where the TOF sensors would read outside the operation zone at the
  // paper's roll; --paper-roll keeps that roll. On the nose it matters: the turned plan leaves fewer shots
  // outside the zone, and each turned shot's pose is the paper's turned about the beam by its beam_roll.
  const std::string paperPath = kOut + "/plan_paper_roll.json";
  const RunResult paper = run("plan --scan " + scanDir() + " --regions nose --paper-roll --out " + paperPath);
  ASSERT_EQ(paper.status, 0) << paper.output;
  const nlohmann::json p = readJson(paperPath);
  ASSERT_FALSE(p.is_discarded());
  const nlohmann::json& paperNose = p["regions"][0];
  const nlohmann::json& nose = j["regions"][1];
  EXPECT_EQ(paperNose["rolled"].get<std::size_t>(), 0u);
  for (const auto& s : paperNose["shots"]) EXPECT_EQ(s["beam_roll"].get<double>(), 0.0);
  EXPECT_GT(paperNose["outside_operation_zone"].get<std::size_t>(), 5u);
  EXPECT_LT(nose["outside_operation_zone"].get<std::size_t>(), paperNose["outside_operation_zone"].get<std::size_t>());
  EXPECT_GT(nose["rolled"].get<std::size_t>(), 0u);
  const ToolPoseParams tool =
      shotPlanParamsFor(defaultCellConfig(), defaultCellConfig().laser.defaults, ShotPattern::Hex).tool;
  std::size_t rolled = 0;
  for (const auto& s : nose["shots"]) {
    const double roll = s["beam_roll"].get<double>();
    rolled += roll != 0.0;
    if (s["beam_tilt"].get<double>() != 0.0) continue;
    const Eigen::Vector3d x(s["position"][0], s["position"][1], s["position"][2]);
    const Eigen::Vector3d n(s["normal"][0], s["normal"][1], s["normal"][2]);
    auto paperPose = toolPoseForShot(x, n, tool);
    ASSERT_TRUE(paperPose);
    UrPose ur;
    for (std::size_t k = 0; k < 6; ++k) ur.v[k] = s["ur_pose"][k].get<double>();
    const Eigen::Matrix3d R = (fromUrPose(ur) * T_E_L).linear(), R0 = paperPose->T_B_L.linear();
    EXPECT_NEAR(R.col(2).dot(R0.col(2)), 1.0, 1e-9);
    EXPECT_NEAR(std::atan2(R0.col(0).cross(R.col(0)).dot(R0.col(2)), R0.col(0).dot(R.col(0))), roll, 1e-6);
  }
  EXPECT_EQ(rolled, nose["rolled"].get<std::size_t>());

  const std::string png = kOut + "/plan_over_regions.png";
  std::filesystem::remove(png);
  const RunResult snap =
      run("snapshot --cloud " + scanDir() + "/segments.ply --regions --plan " + planPath + " --out " + png);
  ASSERT_EQ(snap.status, 0) << snap.output;
  EXPECT_NE(snap.output.find("plan of " + std::to_string(shotCount(read->plan, false)) + " shots"), std::string::npos)
      << snap.output;
  auto image = readImage(png, false);
  ASSERT_TRUE(image) << image.error().message;
  // Planned shots are drawn in their own colour (cyan) over the regions.
  std::size_t shotPixels = 0;
  for (std::size_t i = 0; i + 2 < image->data.size(); i += 3) {
    const int r = image->data[i], g = image->data[i + 1], b = image->data[i + 2];
    shotPixels += std::abs(r - 120) < 30 && std::abs(g - 230) < 30 && b > 225;
  }
  EXPECT_GT(shotPixels, 2000u);
}

TEST(PlanCli, SPathPlansCarryThePapersPathAsWaypoints) {
  ASSERT_EQ(run("segment --scan " + scanDir()).status, 0);
  const std::string planPath = kOut + "/plan_spath.json";
  const RunResult plan = run("plan --scan " + scanDir() + " --regions forehead --pattern s-path --out " + planPath);
  ASSERT_EQ(plan.status, 0) << plan.output;
  const nlohmann::json j = readJson(planPath);
  ASSERT_EQ(j["regions"].size(), 1u);
  const auto& r = j["regions"][0];
  EXPECT_EQ(r["waypoints_from"], "paper_s_path");
  // The forehead is wider than tall: horizontal strips, about as many path points as shots.
  const double ratio = static_cast<double>(r["waypoints"].size()) / static_cast<double>(r["shots"].size());
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.4);
}

TEST(PlanCli, AFlatPatchIsOneCustomRegion) {
  std::filesystem::create_directories(kOut);
  // The paper's 47 x 47 mm patch, held where the cell seats the face, facing the robot.
  const Pose T_B_H = defaultCellConfig().sim.T_B_H;
  Cloud patch;
  patch.hasNormals = true;
  for (SurfacePoint p : test::flatPatch(0.047, 0.00025).points) {
    const Eigen::Vector3d x = T_B_H * Eigen::Vector3d(p.x.x() - 0.0235, p.x.y() - 0.0235, 0.1);
    p.x = x.cast<float>();
    p.n = (T_B_H.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
    patch.points.push_back(p);
  }
  ASSERT_TRUE(writeCloud(kOut + "/patch.ply", patch));
  for (const char* pattern : {"hex", "s-path"}) {
    const std::string out = kOut + "/patch_" + pattern + ".json";
    const RunResult r = run(std::string("plan --cloud ") + kOut + "/patch.ply --pattern " + pattern + " --out " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = readJson(out);
    ASSERT_EQ(j["regions"].size(), 1u);
    EXPECT_EQ(j["regions"][0]["name"], "custom");
    const std::size_t shots = j["regions"][0]["shots"].size();
    if (std::string(pattern) == "hex") {
      EXPECT_GE(shots, 143u);
    } else {
      EXPECT_EQ(shots, 121u);
    }
    EXPECT_EQ(j["regions"][0]["unreachable"].get<std::size_t>(), 0u);
  }
}

TEST(PlanCli, BadInputGetsAReasonAndWritesNoPlan) {
  std::filesystem::create_directories(kOut + "/empty_scan");
  const std::string out = kOut + "/never.json";  // only this test writes (or must not write) it
  std::filesystem::remove(out);
  auto refused = [&](const std::string& args, const std::string& reason) {
    const RunResult r = run(args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(reason), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  };
  refused("plan --scan " + kOut + "/empty_scan --out " + out, "skinlaser segment --scan");
  refused("segment --scan " + kOut + "/empty_scan", "cloud.ply");
  refused("plan --scan " + scanDir() + " --regions chin --out " + out, "unknown region 'chin'");
  refused("plan --scan " + scanDir() + " --spot-mm 50 --out " + out, "spot");
  refused("plan --scan " + scanDir() + " --pattern spiral --out " + out, "s-path or hex");
  refused("plan --scan " + scanDir() + " --cloud x.ply --out " + out, "exactly one of");
  {  // a scan.json without its frontal view
    const std::string d = kOut + "/no_frontal_scan";
    std::filesystem::create_directories(d);
    std::filesystem::copy_file(scanDir() + "/cloud.ply", d + "/cloud.ply",
                               std::filesystem::copy_options::overwrite_existing);
    std::ofstream(d + "/scan.json") << "{\"format\": \"skinlaser-scan\", \"version\": 1}\n";
    refused("segment --scan " + d, "frontal");
  }
  {  // a cloud without normals
    Cloud bare;
    for (const SurfacePoint& p : test::flatPatch(0.02, 0.0005).points) bare.points.push_back(p);
    ASSERT_TRUE(writeCloud(kOut + "/bare.ply", bare));
    refused("plan --cloud " + kOut + "/bare.ply --out " + out, "normals");
  }
  // A snapshot of regions needs labels; of a plan, a plan file.
  const std::string png = kOut + "/never.png";
  std::filesystem::remove(png);
  auto snapshotRefused = [&](const std::string& args, const std::string& reason) {
    const RunResult r = run(args + " --out " + png);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.output.find(reason), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(png)) << args;
  };
  snapshotRefused("snapshot --cloud " + scanDir() + "/cloud.ply --regions", "no region label per point");
  std::ofstream(kOut + "/truncated_plan.json") << "{\"format\": \"skinlaser-plan\", \"regions\": [";
  snapshotRefused("snapshot --cloud " + scanDir() + "/cloud.ply --plan " + kOut + "/truncated_plan.json", "not JSON");
  std::ofstream(kOut + "/nan_plan.json")
      << "{\"format\": \"skinlaser-plan\", \"spot_diameter\": 0.004, \"regions\": [{\"name\": \"nose\", "
         "\"shots\": [{\"position\": [0, 0, null], \"normal\": [0, 0, 1]}]}]}";
  snapshotRefused("snapshot --cloud " + scanDir() + "/cloud.ply --plan " + kOut + "/nan_plan.json",
                  "shot 1: position or normal");
  snapshotRefused("snapshot --regions", "--cloud");
}
