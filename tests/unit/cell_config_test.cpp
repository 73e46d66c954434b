#include "pipeline/cell_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace skinlaser {
namespace {

/// Parses `text`; the test fails if it parses.
std::string errorOf(const std::string& text, const std::string& source = "cell.toml") {
  const auto result = parseCellConfig(text, source);
  EXPECT_FALSE(result.has_value()) << "expected an error for:\n" << text;
  return result ? std::string() : result.error().message;
}

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE((haystack).find(needle), std::string::npos) << (haystack)

TEST(CellConfig, DefaultsAreValid) {
  const CellConfig c = defaultCellConfig();
  const auto ok = validate(c);
  EXPECT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_EQ(c.robot.host, "127.0.0.1");
  EXPECT_EQ(c.robot.ports.dashboard, 29999);
  EXPECT_EQ(c.robot.ports.primary, 30001);
  EXPECT_EQ(c.robot.ports.secondary, 30002);
  EXPECT_EQ(c.robot.ports.rtde, 30004);
  EXPECT_EQ(c.camera.backend.kind, CameraBackend::Kind::Sim);
  EXPECT_EQ(c.laser.trigger.kind, LaserTrigger::Kind::Sim);
  EXPECT_EQ(c.sim.headMesh, "builtin");
  EXPECT_DOUBLE_EQ(c.safety.headTranslationTolerance, 0.003);
  EXPECT_NEAR(c.safety.headRotationTolerance * 180.0 / M_PI, 4.0, 1e-12);
}

TEST(CellConfig, EmptyFileGivesDefaults) {
  const auto c = parseCellConfig("", "empty.toml");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_TRUE(*c == defaultCellConfig());
}

TEST(CellConfig, DefaultRoundTrip) {
  const CellConfig d = defaultCellConfig();
  const std::string text = toToml(d);
  const auto c = parseCellConfig(text, "default.toml");
  ASSERT_TRUE(c.has_value()) << c.error().message << "\n" << text;
  EXPECT_TRUE(*c == d);
  EXPECT_EQ(toToml(*c), text);
}

TEST(CellConfig, NonDefaultRoundTrip) {
  CellConfig d = defaultCellConfig();
  d.robot.host = "ur5.cell.local";
  d.robot.controller = ControllerGeneration::Cb3;
  d.robot.rtdeFrequency = 125.0;
  d.robot.realtimePriority = 0;
  d.laser.controlHost = "10.0.0.31";
  d.laser.controlPort = 4000;
  d.endEffector.T_E_C = makePose(rotX(0.1) * rotZ(1.3), {0.01, -0.0723, 0.0451});
  d.endEffector.tof[1].direction = Eigen::Vector3d(0.05, -0.02, 1.0).normalized();
  d.endEffector.tof[2].device = "/dev/ttyUSB2";
  d.camera.backend = CameraBackend{CameraBackend::Kind::Recording, "/data/session \"1\""};
  d.camera.intrinsics.fx = 575.123456789;
  d.laser.trigger = LaserTrigger{LaserTrigger::Kind::RobotDigitalOutput, 3};
  d.laser.defaults.pulseEnergy = 0.35;
  d.sim.T_B_H = makePose(rotZ(0.2) * d.sim.T_B_H.linear(), {0.55, 0.1, 0.25});
  d.sim.portOffset = 100;
  ASSERT_TRUE(validate(d).has_value()) << validate(d).error().message;
  const auto c = parseCellConfig(toToml(d));
  ASSERT_TRUE(c.has_value()) << c.error().message << "\n" << toToml(d);
  EXPECT_TRUE(*c == d) << toToml(*c);
}

TEST(CellConfig, PartialFileOverridesOnlyWhatItSets) {
  const auto c = parseCellConfig(R"(
[camera.intrinsics]
fx = 600          # an integer is accepted where a number is expected
[robot.ports]
rtde = 31004
[[end_effector.tof]]
[[end_effector.tof]]
device = "/dev/ttyUSB1"
[[end_effector.tof]]
)");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  CellConfig expected = defaultCellConfig();
  expected.camera.intrinsics.fx = 600.0;
  expected.robot.ports.rtde = 31004;
  expected.endEffector.tof[1].device = "/dev/ttyUSB1";
  EXPECT_TRUE(*c == expected) << toToml(*c);
}

TEST(CellConfig, ControllerSetsTheDefaultRtdeFrequency) {
  const auto c = parseCellConfig("[robot]\ncontroller = \"cb3\"\n");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->robot.controller, ControllerGeneration::Cb3);
  EXPECT_EQ(c->robot.rtdeFrequency, 125.0);
  const std::string e = errorOf("[robot]\ncontroller = \"cb3\"\nrtde_frequency_hz = 500\n");
  EXPECT_CONTAINS(e, "robot.rtde_frequency_hz");
  EXPECT_CONTAINS(e, "must be in (0, 125]");
}

TEST(CellConfig, LaserDefaultsPassValidateWithConfiguredLimits) {
  const CellConfig d = defaultCellConfig();
  const auto ok = validate(d.laser.defaults, d.laser.limits);
  EXPECT_TRUE(ok.has_value()) << ok.error().message;

  const auto c = parseCellConfig(R"(
[laser.limits]
max_pulse_energy_j = 1.0
max_fluence_j_per_cm2 = 8
[laser.defaults]
spot_diameter_m = 0.003
pulse_energy_j = 0.5
)");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_TRUE(validate(c->laser.defaults, c->laser.limits).has_value());
  EXPECT_EQ(c->laser.limits.maxFluenceJPerCm2, 8.0);
}

TEST(CellConfig, LaserDefaultsOutsideTheConfiguredLimitsAreRejected) {
  std::string e = errorOf("[laser.limits]\nmax_pulse_energy_j = 0.5\n");
  EXPECT_CONTAINS(e, "laser.defaults.pulse_energy_j");
  EXPECT_CONTAINS(e, "must be in [0.01, 0.5] J");
  // 0.6 J on a 2 mm spot is 19 J/cm^2, above the 12 J/cm^2 limit.
  e = errorOf("[laser.defaults]\nspot_diameter_m = 0.002\n");
  EXPECT_CONTAINS(e, "laser.defaults");
  EXPECT_CONTAINS(e, "fluence");
  EXPECT_CONTAINS(e, "exceeds the limit");
}

TEST(CellConfig, FluenceIsNeverAKey) {
  const std::string e = errorOf("[laser.defaults]\nfluence_j_per_cm2 = 5.0\n");
  EXPECT_CONTAINS(e, "laser.defaults.fluence_j_per_cm2");
  EXPECT_CONTAINS(e, "unknown key");
  EXPECT_CONTAINS(e, "derived");
}

TEST(CellConfig, UnknownTopLevelKey) {
  const std::string e = errorOf("[camra]\nbackend = \"sim\"\n");
  EXPECT_CONTAINS(e, "cell.toml:1:2: camra: ");
  EXPECT_CONTAINS(e, "unknown key; did you mean 'camera'?");
}

TEST(CellConfig, UnknownNestedKey) {
  const std::string e = errorOf("[camera.intrinsics]\nfx = 570.0\nfz = 570.0\n");
  EXPECT_CONTAINS(e, "cell.toml:3:1: camera.intrinsics.fz: ");
  EXPECT_CONTAINS(e, "unknown key; did you mean 'fx'?");

  const std::string units = errorOf("[camera]\nframe_rate = 30\n");
  EXPECT_CONTAINS(units, "camera.frame_rate: unknown key; did you mean 'frame_rate_hz'?");

  const std::string deep = errorOf("[[end_effector.tof]]\n[[end_effector.tof]]\nrange_m = 1\n[[end_effector.tof]]\n");
  EXPECT_CONTAINS(deep, "end_effector.tof[1].range_m: unknown key");

  const std::string far = errorOf("[safety.max_age]\nsomething_else = 1\n");
  EXPECT_CONTAINS(far, "safety.max_age.something_else: unknown key; expected one of: camera_s, tof_s, robot_state_s");
}

TEST(CellConfig, WrongType) {
  std::string e = errorOf("[camera.intrinsics]\nfx = \"570\"\n");
  EXPECT_CONTAINS(e, "cell.toml:2:6: camera.intrinsics.fx: expected a number, got a string");
  e = errorOf("[camera.intrinsics]\nwidth = 640.0\n");
  EXPECT_CONTAINS(e, "camera.intrinsics.width: expected an integer, got a floating-point number");
  e = errorOf("[robot]\nhost = 127\n");
  EXPECT_CONTAINS(e, "robot.host: expected a string, got an integer");
  e = errorOf("robot = 5\n");
  EXPECT_CONTAINS(e, "robot: expected a table, got an integer");
  e = errorOf("[end_effector.laser]\ntranslation_m = [0.0, \"x\", 0.1]\n");
  EXPECT_CONTAINS(e, "end_effector.laser.translation_m[1]: expected a number, got a string");
  e = errorOf("[end_effector.laser]\ntranslation_m = [0.0, 0.1]\n");
  EXPECT_CONTAINS(e, "end_effector.laser.translation_m: expected an array of 3 numbers, got 2 elements");
  e = errorOf("[[end_effector.tof]]\n");
  EXPECT_CONTAINS(e, "end_effector.tof: expected exactly 3 sensors, got 1");
}

TEST(CellConfig, OutOfRange) {
  std::string e = errorOf("[camera.intrinsics]\nfx = 0\n");
  EXPECT_CONTAINS(e, "cell.toml:2:6: camera.intrinsics.fx: must be in (0, 5000], got 0");
  e = errorOf("[camera.intrinsics]\nfy = 6000.5\n");
  EXPECT_CONTAINS(e, "camera.intrinsics.fy: must be in (0, 5000], got 6000.5");
  e = errorOf("[robot.ports]\nrtde = 70000\n");
  EXPECT_CONTAINS(e, "robot.ports.rtde: must be in [1, 65535], got 70000");
  e = errorOf("[robot.ports]\nprimary = 29999\n");
  EXPECT_CONTAINS(e, "robot.ports.primary: must differ from robot.ports.dashboard");
  e = errorOf("[laser]\ncontrol_port = 0\n");
  EXPECT_CONTAINS(e, "laser.control_port: must be in [1, 65535], got 0");
  e = errorOf("[laser]\ncontrol_host = \"a b\"\n");
  EXPECT_CONTAINS(e, "laser.control_host: must be a host name or IP address without spaces");
  e = errorOf("[robot]\nrealtime_priority = 100\n");
  EXPECT_CONTAINS(e, "robot.realtime_priority: must be in [0, 99], got 100");
  e = errorOf("[robot.ports]\nprimary = 29999\n");
  EXPECT_CONTAINS(e, "robot.ports.primary: must differ from robot.ports.dashboard");
  e = errorOf("[laser]\ntrigger = \"robot-digital-output:9\"\n");
  EXPECT_CONTAINS(e, "laser.trigger: ");
  EXPECT_CONTAINS(e, "0..7");
  e = errorOf("[camera]\nbackend = \"kinect\"\n");
  EXPECT_CONTAINS(e, "camera.backend: must be \"sim\", \"recording:<dir>\" or \"openni2\", got \"kinect\"");
  e = errorOf("[safety]\noperation_max_m = 0.105\n");
  EXPECT_CONTAINS(e, "safety.operation_max_m: must be in (0.11, 0.5]");
  e = errorOf("version = 2\n");
  EXPECT_CONTAINS(e, "version: unsupported format version 2");
}

TEST(CellConfig, ValueFromTheFileConflictingWithADefaultNamesTheKey) {
  // The danger zone must be measurable by the sensors (range_min_m = 0.1 m by default).
  const std::string e = errorOf("[safety]\ndanger_distance_m = 0.05\n");
  EXPECT_CONTAINS(e, "cell.toml:2:21: safety.danger_distance_m: must be at least end_effector.tof[0].range_min_m");
  // A sensor that cannot see the operation zone at the standoff.
  const std::string g =
      errorOf("[[end_effector.tof]]\n[[end_effector.tof]]\nposition_m = [0.0, 0.0, 0.0]\n[[end_effector.tof]]\n");
  EXPECT_CONTAINS(g, "end_effector.tof[1]: reads 0.175 m on a flat skin at the standoff");
}

TEST(CellConfig, NanAndInfinityAreRejected) {
  std::string e = errorOf("[camera.intrinsics]\ncx = nan\n");
  EXPECT_CONTAINS(e, "camera.intrinsics.cx: must be a finite number, got nan");
  e = errorOf("[safety]\nstandoff_m = inf\n");
  EXPECT_CONTAINS(e, "safety.standoff_m: must be a finite number, got inf");
  e = errorOf("[sim.head_pose]\ntranslation_m = [0.6, -inf, 0.3]\n");
  EXPECT_CONTAINS(e, "sim.head_pose.translation_m[1]: must be a finite number, got -inf");
  e = errorOf("[end_effector.camera]\nrotation = [[1, 0, 0], [0, 1, 0], [0, 0, +nan]]\n");
  EXPECT_CONTAINS(e, "end_effector.camera.rotation[2][2]: must be a finite number, got nan");

  CellConfig c = defaultCellConfig();
  c.camera.depthScale = std::nan("");
  const auto ok = validate(c);
  ASSERT_FALSE(ok.has_value());
  EXPECT_CONTAINS(ok.error().message, "camera.depth_scale_m: must be a finite number, got nan");
}

TEST(CellConfig, NonOrthonormalRotation) {
  std::string e = errorOf("[end_effector.camera]\nrotation = [[1, 0, 0], [0, 1, 0.1], [0, 0, 1]]\n");
  EXPECT_CONTAINS(e, "cell.toml:2:12: end_effector.camera.rotation: is not orthonormal");
  e = errorOf("[sim.head_pose]\nrotation = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]\n");
  EXPECT_CONTAINS(e, "sim.head_pose.rotation: is a reflection (determinant -1), not a rotation");
  e = errorOf("[end_effector.laser]\nrotation = [[1, 0, 0], [0, 1, 0]]\n");
  EXPECT_CONTAINS(e, "end_effector.laser.rotation: expected 3 rows of 3 numbers");

  // Within the tolerance: accepted and projected onto the nearest rotation.
  const auto c = parseCellConfig("[end_effector.laser]\nrotation = [[1, 0, 0], [0, 1, 1e-7], [0, -1e-7, 1]]\n");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  const Eigen::Matrix3d R = c->endEffector.T_E_L.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(CellConfig, DirectionsAreNormalisedAndZeroIsAnError) {
  const std::string e =
      errorOf("[[end_effector.tof]]\ndirection = [0, 0, 0]\n[[end_effector.tof]]\n[[end_effector.tof]]\n");
  EXPECT_CONTAINS(e, "cell.toml:2:13: end_effector.tof[0].direction: must be a nonzero vector");
  const auto c =
      parseCellConfig("[[end_effector.tof]]\ndirection = [0, 0, 2]\n[[end_effector.tof]]\n[[end_effector.tof]]\n");
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->endEffector.tof[0].direction, Eigen::Vector3d(0, 0, 1));
}

TEST(CellConfig, SyntaxErrorGivesLineAndColumn) {
  const auto r = parseCellConfig("[robot]\nhost = \"127.0.0.1\"\nrtde_frequency_hz = = 3\n", "bad.toml");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::FileCorrupt);
  EXPECT_CONTAINS(r.error().message, "bad.toml:3:");
  EXPECT_CONTAINS(r.error().message, "TOML syntax error");
  const std::string e = errorOf("[robot\n", "unclosed.toml");
  EXPECT_CONTAINS(e, "unclosed.toml:1:");
}

TEST(CellConfig, LoadFileResolvesRelativePathsAndReportsThePath) {
  const std::filesystem::path dir = std::filesystem::path(LASER_TEST_OUT) / "cell_config_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "cell.toml";
  {
    std::ofstream out(file);
    out << "[sim]\nhead_mesh = \"meshes/head.glb\"\n[camera]\nbackend = \"recording:rec1\"\n";
  }
  const auto c = loadCellConfig(file);
  ASSERT_TRUE(c.has_value()) << c.error().message;
  EXPECT_EQ(c->sim.headMesh, (dir / "meshes/head.glb").string());
  EXPECT_EQ(c->camera.backend.kind, CameraBackend::Kind::Recording);
  EXPECT_EQ(c->camera.backend.recordingDir, (dir / "rec1").string());

  {
    std::ofstream out(file);
    out << "[camera.intrinsics]\nfx = -1\n";
  }
  const auto bad = loadCellConfig(file);
  ASSERT_FALSE(bad.has_value());
  EXPECT_CONTAINS(bad.error().message, file.string() + ":2:6: camera.intrinsics.fx: must be in (0, 5000]");

  const auto missing = loadCellConfig(dir / "missing.toml");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, ErrorCode::FileNotFound);
  EXPECT_CONTAINS(missing.error().message, "missing.toml");
}

TEST(CellConfig, BackendSpellings) {
  EXPECT_EQ(toString(*parseCameraBackend("openni2")), "openni2");
  EXPECT_EQ(toString(*parseCameraBackend("recording:/x/y")), "recording:/x/y");
  EXPECT_FALSE(parseCameraBackend("recording:").has_value());
  EXPECT_EQ(parseLaserTrigger("robot-digital-output:7")->digitalOutput, 7);
  EXPECT_FALSE(parseLaserTrigger("robot-digital-output:").has_value());
  EXPECT_FALSE(parseLaserTrigger("robot-digital-output:1x").has_value());
  EXPECT_EQ(toString(*parseLaserTrigger("robot-digital-output:0")), "robot-digital-output:0");
}

}  // namespace
}  // namespace skinlaser
