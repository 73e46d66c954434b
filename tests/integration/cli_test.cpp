// The `skinlaser` executable as a user runs it: help, version, snapshot, config, demo, bad input.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/image.hpp"
#include "run_cli.hpp"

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

TEST(Cli, DemoWritesItsResults) {
  const std::string dir = kOut + "/demo";
  std::filesystem::remove_all(dir);
  const RunResult r = run("demo --out " + dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"builtin_head_cloud.ply", "head_front.png", "head_left.png", "cloud_front.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
}
