// The dry run of a plan on the simulated cell (`skinlaser sim` in its own process) through the real UR
// driver: a 20 x 20 mm patch where the seated patient's face is, planned as one region, visited shot by
// shot with the laser never armed; STOP part-way leaves the robot at rest; bad input fails before moving.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <thread>

#include "devices/ur_robot.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/shot_plan.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "sim_process.hpp"
#include "worker/dry_run_task.hpp"

using namespace skinlaser;
using namespace std::chrono_literals;

namespace {

/// A flat patch facing the robot (normal -x in B) 80 mm in front of the simulated head's centre.
std::vector<SurfacePoint> patchInFrontOfTheHead(double side = 0.02, double spacing = 0.0005) {
  std::vector<SurfacePoint> points;
  for (double y = -side / 2; y <= side / 2 + 1e-9; y += spacing) {
    for (double z = -side / 2; z <= side / 2 + 1e-9; z += spacing) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(0.62f, static_cast<float>(y), static_cast<float>(0.30 + z));
      p.n = -Eigen::Vector3f::UnitX();
      points.push_back(p);
    }
  }
  return points;
}

ShotPlan planPatch(const CellConfig& config) {
  const auto points = patchInFrontOfTheHead();
  const std::vector<FaceRegion> labels(points.size(), FaceRegion::Custom);
  const std::vector<FaceRegion> regions = {FaceRegion::Custom};
  ShotPlanParams params;
  params.layout.spotDiameter = 0.004;
  params.tool.T_E_L = config.endEffector.T_E_L;
  params.pointArea = 0.0005 * 0.0005;
  auto plan = planShots(points, labels, regions, params);
  EXPECT_TRUE(plan) << (plan ? "" : plan.error().message);
  return plan ? *plan : ShotPlan{};
}

std::size_t reachable(const ShotPlan& plan) {
  std::size_t n = 0;
  for (const RegionPlan& r : plan.regions)
    for (const PlannedShot& s : r.shots) n += s.joints.has_value();
  return n;
}

/// The default cell on the test's simulator. Robot state counts as stale after 200 ms instead of 20: the
/// test machine is shared (the driver's own tests judge it as generously); the laser stays disarmed.
CellConfig cellFor(const test::SimProcess& sim) {
  CellConfig config = defaultCellConfig();
  config.sim.portOffset = sim.portOffset();
  config.safety.maxRobotStateAge = 0.2;
  return config;
}

}  // namespace

TEST(DryRun, VisitsEveryShotInOrderWithinAMillimetre) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  const CellConfig config = cellFor(sim);
  const ShotPlan plan = planPatch(config);
  ASSERT_EQ(plan.regions.size(), 1u);
  const std::size_t shots = reachable(plan);
  ASSERT_GE(shots, 15u);
  ASSERT_EQ(shots, plan.regions[0].shots.size()) << "every shot of the patch should be reachable";

  app::DryRunParams params = app::dryRunParams(config);
  app::DryRunProgress progress;
  std::atomic<bool> cancel{false};
  std::vector<std::string> lines;
  auto summary = app::runDryRun(
      plan, params, [&](const std::string& l) { lines.push_back(l); }, progress, cancel);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->visited, shots);
  EXPECT_EQ(progress.visited.load(), shots);
  EXPECT_EQ(progress.total.load(), shots);
  EXPECT_LT(summary->maxPositionError, 1e-3);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.front().find("laser stays disarmed"), std::string::npos) << lines.front();
  EXPECT_NE(lines.back().find("dry run done"), std::string::npos) << lines.back();

  // The robot is back at the scan's start pose and at rest.
  devices::UrRobotParams rp = devices::urRobotParams(config, config.sim.portOffset);
  auto robot = devices::UrRobot::connect(rp);
  ASSERT_TRUE(robot) << robot.error().message;
  auto state = (*robot)->waitForState(0, 2000ms);
  ASSERT_TRUE(state) << state.error().message;
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(state->q[std::size_t(j)], config.scan.startJoints[std::size_t(j)], 1e-3) << j;
}

TEST(DryRun, StopPartWayEndsItCancelledWithTheRobotAtRest) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  const CellConfig config = cellFor(sim);
  const ShotPlan plan = planPatch(config);
  const std::size_t shots = reachable(plan);
  ASSERT_GE(shots, 15u);

  app::DryRunParams params = app::dryRunParams(config);
  app::DryRunProgress progress;
  std::atomic<bool> cancel{false};
  Expected<app::DryRunSummary> result = makeError(ErrorCode::InvalidArgument, "not run");
  std::thread worker([&] { result = app::runDryRun(plan, params, nullptr, progress, cancel); });
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (progress.visited.load() < 3 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  cancel = true;
  worker.join();
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::Cancelled) << result.error().message;
  EXPECT_NE(result.error().message.find("stopped by the operator"), std::string::npos);
  EXPECT_GE(progress.visited.load(), 3u);
  EXPECT_LT(progress.visited.load(), shots);

  devices::UrRobotParams rp = devices::urRobotParams(config, config.sim.portOffset);
  auto robot = devices::UrRobot::connect(rp);
  ASSERT_TRUE(robot) << robot.error().message;
  auto state = (*robot)->waitForState(0, 2000ms);
  ASSERT_TRUE(state) << state.error().message;
  EXPECT_LT(Eigen::Map<const Eigen::Vector3d>(state->tcpSpeed.data()).norm(), 1e-3);
}

TEST(DryRun, NearTheWristSingularityItSlowsDownInsteadOfTrippingTheController) {
  // Shots 3 mm apart, each tilted 4 degrees further, with |sin q5| about 0.12: at the laser's pace the
  // wrist would exceed its acceleration limit (the controller's protective stop, see UrRobotSim).
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  const CellConfig config = cellFor(sim);
  Joints q = config.scan.startJoints;
  q[4] = 0.12;
  ShotPlan plan;
  plan.regions.push_back(RegionPlan{});
  plan.regions[0].name = "custom";
  Pose T = forwardKinematics(q);
  for (int i = 0; i < 6; ++i) {
    PlannedShot shot;
    shot.pose.T_B_E = T;
    shot.joints = checkReachable(T, q, {}, SingularityMargins{0.05, 0.05, 0.01}).value_or(Joints{});
    ASSERT_TRUE(checkReachable(T, q, {}, SingularityMargins{0.05, 0.05, 0.01})) << "shot " << i;
    q = *shot.joints;
    shot.normal = -T.linear().col(2);
    shot.position = T.translation();
    plan.regions[0].shots.push_back(shot);
    T.linear() = T.linear() * Eigen::AngleAxisd(4.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() += T.linear() * Eigen::Vector3d(0.003, 0, 0);
  }
  app::DryRunParams params = app::dryRunParams(config);
  params.motion.approachDistance = 0.01;
  app::DryRunProgress progress;
  std::atomic<bool> cancel{false};
  auto summary = app::runDryRun(plan, params, nullptr, progress, cancel);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->visited, 6u);
  EXPECT_GE(summary->slowed, 1u);
  EXPECT_LT(summary->maxPositionError, 1e-3);
}

TEST(DryRun, BadInputFailsBeforeTheRobotMoves) {
  CellConfig config = defaultCellConfig();
  config.sim.portOffset = 29500;  // nothing listens there
  app::DryRunProgress progress;
  std::atomic<bool> cancel{false};
  app::DryRunParams params = app::dryRunParams(config);

  // No reachable shot: refused without connecting.
  ShotPlan empty;
  empty.regions.push_back(RegionPlan{});
  auto none = app::runDryRun(empty, params, nullptr, progress, cancel);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no reachable shot"), std::string::npos) << none.error().message;

  // Absurd speed.
  ShotPlan one;
  one.regions.push_back(RegionPlan{});
  PlannedShot shot;
  shot.joints = Joints{};
  one.regions[0].shots.push_back(shot);
  params.motion.toolSpeed = -1;
  auto speed = app::runDryRun(one, params, nullptr, progress, cancel);
  ASSERT_FALSE(speed);
  EXPECT_EQ(speed.error().code, ErrorCode::InvalidArgument);

  // No cell: the robot's error, named (the shot itself is a usable pose).
  params.motion.toolSpeed = 0.04;
  one.regions[0].shots[0].joints = config.scan.startJoints;
  one.regions[0].shots[0].pose.T_B_E = forwardKinematics(config.scan.startJoints);
  one.regions[0].shots[0].normal = -one.regions[0].shots[0].pose.T_B_E.linear().col(2);
  auto unreachableCell = app::runDryRun(one, params, nullptr, progress, cancel);
  ASSERT_FALSE(unreachableCell);
  EXPECT_NE(unreachableCell.error().message.find("dry run: robot"), std::string::npos)
      << unreachableCell.error().message;
}
