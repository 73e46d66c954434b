// The `skinlaser` executable as a user runs it: help, version, snapshot, config, the headless demo, bad input.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/cell_config.hpp"
#include "pipeline/image.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/treatment_motion.hpp"
#include "pipeline/ur_pose.hpp"
#include "port_offsets.hpp"
#include "run_cli.hpp"

using namespace skinlaser;

namespace {

using skinlaser::test::RunResult;

RunResult run(const std::string& args) {
  return skinlaser::test::runSkinlaser(args);
}

const std::string kOut = std::string(LASER_TEST_OUT) + "/cli";

}  // namespace

TEST(Cli, HelpAndVersion) {
  const RunResult help = run("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* cmd : {"snapshot", "config", "demo"}) EXPECT_NE(help.output.find(cmd), std::string::npos) << cmd;
  const RunResult version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.output.find("skinlaser "), std::string::npos);
  const RunResult snapHelp = run("snapshot --help");
  EXPECT_EQ(snapHelp.status, 0);
  EXPECT_NE(snapHelp.output.find("--yaw"), std::string::npos);
  EXPECT_NE(run("no-such-command").status, 0);
}

TEST(Cli, SnapshotOfTheBuiltinHeadAndTheLeePerrySmithScan) {
  std::filesystem::create_directories(kOut);
  const std::string builtin = kOut + "/builtin.png";
  const RunResult a = run("snapshot --out " + builtin + " --size 320x200");
  ASSERT_EQ(a.status, 0) << a.output;
  EXPECT_NE(a.output.find(builtin), std::string::npos) << "prints where the image is";
  auto img = skinlaser::readImage(builtin);
  ASSERT_TRUE(img.has_value());
  EXPECT_EQ(img->width, 320);
  EXPECT_EQ(img->height, 200);

  const std::string data = std::string(LASER_TEST_DATA) + "/head/leeperrysmith/";
  const std::string lps = kOut + "/lps.png";
  const RunResult b = run("snapshot --mesh " + data + "LeePerrySmith.glb --texture " + data +
                          "Map-COL.jpg --flip-v --yaw 30 --out " + lps + " --size 320x200");
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_TRUE(skinlaser::readImage(lps).has_value());
}

TEST(Cli, BadInputGivesAClearErrorAndNoOutput) {
  std::filesystem::create_directories(kOut);
  const std::string corrupt = kOut + "/corrupt.ply";
  std::ofstream(corrupt) << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nend_header\n";
  const std::string out = kOut + "/never.png";
  std::filesystem::remove(out);
  const RunResult r = run("snapshot --cloud " + corrupt + " --out " + out);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("corrupt.ply"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  const RunResult missing = run("snapshot --mesh " + kOut + "/missing.glb --out " + out);
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("missing.glb"), std::string::npos);
  const RunResult size = run("snapshot --size 0x-3 --out " + out);
  EXPECT_NE(size.status, 0);
}

TEST(Cli, ConfigPrintAndCheck) {
  std::filesystem::create_directories(kOut);
  const RunResult d = run("config --print-default");
  ASSERT_EQ(d.status, 0);
  const std::string path = kOut + "/cell.toml";
  std::ofstream(path) << d.output;
  const RunResult ok = run("config --check " + path);
  EXPECT_EQ(ok.status, 0) << ok.output;
  std::ofstream(kOut + "/bad.toml") << "[camera.intrinsics]\nfx = \"fast\"\n";
  const RunResult bad = run("config --check " + kOut + "/bad.toml");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("camera.intrinsics.fx"), std::string::npos) << bad.output;
}

// The headless main job: scan -> segment -> plan on a simulated cell the demo starts itself.
TEST(Cli, DemoScansSegmentsAndPlansHeadless) {
  const std::string dir = kOut + "/demo";
  std::filesystem::remove_all(dir);
  RunResult r;
  for (int attempt = 0; attempt < 3; ++attempt) {  // another test's cell may hold the ports: try another offset
    const int offset = test::PortOffsets{6000, 4000, 5, 1}.at(attempt);
    r = run("demo --headless --out " + dir + " --port-offset " + std::to_string(offset));
    if (r.output.find("cannot start the simulated cell") == std::string::npos) break;
  }
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* step : {"[1/5] starting the simulated cell", "[2/5] scanning", "viewpoint 7/7", "[3/5] segmenting",
                           "[4/5] planning", "[5/5] rendering", "demo done"}) {
    EXPECT_NE(r.output.find(step), std::string::npos) << step << "\n" << r.output;
  }
  std::filesystem::path scan;
  for (const auto& e : std::filesystem::directory_iterator(dir)) scan = e.path();
  ASSERT_FALSE(scan.empty());
  for (const char* f : {"cloud.ply", "scan.json", "segments.ply", "regions.json", "plan.json", "snapshots/1_scan.png",
                        "snapshots/2_regions.png", "snapshots/3_plan.png"}) {
    EXPECT_TRUE(std::filesystem::exists(scan / f)) << f;
  }
  auto plan = readPlanJson((scan / "plan.json").string());
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->plan.regions.size(), 7u);
  for (const RegionPlan& region : plan->plan.regions) {
    EXPECT_FALSE(region.error) << region.name << ": " << region.error->message;
    EXPECT_GT(region.shots.size(), 10u) << region.name;
    EXPECT_LT(region.coverage.overlapFraction, 1e-4) << region.name;
    EXPECT_GT(region.coverage.coveredFraction, 0.3) << region.name;
  }
  EXPECT_EQ(shotCount(plan->plan, true), shotCount(plan->plan, false));  // the seated head is reachable everywhere
  // The robot can run it, as the dry run plans it: every move checked in joint space; few lines replaced
  // by hops.
  TreatmentMotionParams motionParams;
  motionParams.T_E_L = defaultCellConfig().endEffector.T_E_L;
  auto motion = planTreatmentMotion(plan->plan, defaultCellConfig().scan.startJoints, motionParams);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->shots, shotCount(plan->plan, true));
  EXPECT_LE(motion->hops, motion->shots / 50) << motion->hops << " hops";
}

TEST(Cli, DryRunRefusesABadPlanAndAMissingCell) {
  std::filesystem::create_directories(kOut);
  const RunResult missing = run("dry-run --plan " + kOut + "/missing_plan.json");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("missing_plan.json"), std::string::npos) << missing.output;
  const std::string corrupt = kOut + "/corrupt_plan.json";
  std::ofstream(corrupt) << "{\"format\": \"skinlaser-plan\", \"regions\": [";
  const RunResult bad = run("dry-run --plan " + corrupt);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("corrupt_plan.json"), std::string::npos) << bad.output;
  // A good plan (one reachable shot) with no cell listening: the robot's error, after no motion at all.
  ShotPlan plan;
  plan.regions.push_back(RegionPlan{});
  plan.regions[0].name = "custom";
  PlannedShot shot;
  shot.joints = defaultCellConfig().scan.startJoints;
  shot.pose.T_B_E = forwardKinematics(*shot.joints);
  shot.pose.ur = toUrPose(shot.pose.T_B_E);
  shot.normal = -shot.pose.T_B_E.linear().col(2);
  shot.position = shot.pose.T_B_E.translation();
  plan.regions[0].shots.push_back(shot);
  const std::string good = kOut + "/one_shot_plan.json";
  ASSERT_TRUE(writePlanJson(good, plan, PlanJsonInfo{}));
  const RunResult noCell = run("dry-run --plan " + good + " --port-offset 29400");
  EXPECT_NE(noCell.status, 0);
  EXPECT_NE(noCell.output.find("dry run: robot"), std::string::npos) << noCell.output;
}

TEST(Cli, DemoRefusesACellItCannotStart) {
  // Another process holds the demo's dashboard port: the demo says so and suggests another offset.
  int offset = -1, fd = -1;
  for (int attempt = 0; attempt < 20 && offset < 0; ++attempt) {  // a port no other test holds
    const int candidate = test::PortOffsets{16000, 3000, 3, 1}.at(attempt);
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    const int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(29999 + candidate));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 && ::listen(fd, 1) == 0) {
      offset = candidate;
    } else {
      ::close(fd);
    }
  }
  ASSERT_GE(offset, 0) << "no free port to hold";
  const RunResult r = run("demo --headless --out " + kOut + "/demo_refused --port-offset " + std::to_string(offset));
  ::close(fd);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("try --port-offset"), std::string::npos) << r.output;
}
