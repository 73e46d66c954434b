// The UR5 driver (devices::UrRobot) against `skinlaser sim` started as a separate process: every byte goes
// over loopback TCP through the real UR ports (shifted by the test's port offset). Timeouts are hang
// guards; the assertions are on positions, speeds and states, never on wall-clock time.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <variant>

#include "devices/realtime_thread.hpp"
#include "devices/robot_io_laser.hpp"
#include "devices/tcp_socket.hpp"
#include "devices/ur_robot.hpp"
#include "eventually.hpp"
#include "line_path.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "pipeline/ur_pose.hpp"
#include "sim_process.hpp"
#include "tcp_proxy.hpp"

using namespace skinlaser;
using namespace std::chrono_literals;
using devices::UrRobot;
using devices::UrRobotState;

namespace {

using test::kLineDirection;
using test::kLineLength;
using test::kLineSpeed;
using test::lineStart;
using test::streamLine;

devices::UrRobotParams paramsFor(const test::SimProcess& sim) {
  devices::UrRobotParams p = devices::urRobotParams(defaultCellConfig(), sim.portOffset());
  p.maxStateAge = 200ms;  // the test machine is shared: judge staleness generously here
  return p;
}

std::unique_ptr<UrRobot> connectRobot(const devices::UrRobotParams& params) {
  auto r = UrRobot::connect(params);
  EXPECT_TRUE(r) << (r ? "" : r.error().message);
  return r ? std::move(*r) : nullptr;
}

/// Powers on, starts the control program and moves (joint move) to the line's start.
void prepare(UrRobot& robot, const test::SimProcess& sim) {
  auto on = robot.powerOn();
  ASSERT_TRUE(on) << on.error().message;
  auto started = robot.startControl();
  ASSERT_TRUE(started) << started.error().message;
  // The threads that feed the watchdog run under SCHED_FIFO wherever this process may use it.
  bool mayUseFifo = false;
  std::thread([&] { mayUseFifo = devices::makeThisThreadRealtime(80).has_value(); }).join();
  // So do the simulated controller's (its control loop, program and RTDE sessions).
  if (mayUseFifo) {
    EXPECT_EQ(robot.scheduling(), "keepalive SCHED_FIFO 80, state reader SCHED_FIFO 80");
    EXPECT_NE(sim.output().find("controller real-time threads: SCHED_FIFO 80\n"), std::string::npos) << sim.output();
  } else {
    EXPECT_NE(robot.scheduling().find("normal (SCHED_FIFO 80 refused"), std::string::npos) << robot.scheduling();
    EXPECT_NE(sim.output().find("controller real-time threads: normal (SCHED_FIFO 80 refused"), std::string::npos)
        << sim.output();
  }
  auto q = checkReachable(lineStart(), robot.state().q);
  ASSERT_TRUE(q) << q.error().message;
  auto moved = robot.moveJ(*q, 1.5, 3.0);
  ASSERT_TRUE(moved) << moved.error().message;
  const UrRobotState s = robot.state();
  EXPECT_LT((s.T_B_E.translation() - lineStart().translation()).norm(), 1e-4);
  EXPECT_LT(rotationAngleBetween(s.T_B_E, lineStart()), 1e-3);
}

}  // namespace

TEST(UrRobotSim, StreamsAStraightLineWithTheToolAlongTheNormal) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  auto robot = connectRobot(paramsFor(sim));
  ASSERT_TRUE(robot);
  EXPECT_EQ(robot->controllerVersion().major, 5u);
  EXPECT_DOUBLE_EQ(robot->stateFrequency(), 500.0);
  prepare(*robot, sim);
  if (HasFatalFailure()) return;

  (void)robot->takeHistory();
  auto streamed = streamLine(*robot, 125.0, 1.0);
  ASSERT_TRUE(streamed) << streamed.error().message;
  const std::vector<UrRobotState> history = robot->takeHistory();
  const test::LineScore line = test::scoreLine(history);
  EXPECT_GT(line.samples, 1500u);  // ~4.75 s at 500 Hz
  EXPECT_LT(line.maxCrossTrack, 1e-4) << "m";
  EXPECT_LT(line.maxAngle, 2e-3) << "rad";
  EXPECT_NEAR(line.midSpeed, kLineSpeed, 0.02 * kLineSpeed);

  const UrRobotState end = robot->state();
  Pose target = lineStart();
  target.translation() += kLineLength * kLineDirection;
  EXPECT_LT((end.T_B_E.translation() - target.translation()).norm(), 1e-4);
  EXPECT_FALSE(end.stale) << end.staleReason;
  EXPECT_EQ(end.safetyMode, devices::ur::SafetyMode::Normal);

  // Back along the line with a blocking moveL; then stopControl ends the program.
  auto back = robot->moveL(lineStart(), 0.1, 0.5);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_LT((robot->state().T_B_E.translation() - lineStart().translation()).norm(), 1e-4);
  auto stopped = robot->stopControl();
  ASSERT_TRUE(stopped) << stopped.error().message;
  EXPECT_FALSE(robot->controlRunning());
  auto refused = robot->moveL(target, 0.1, 0.5);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("not started"), std::string::npos) << refused.error().message;
}

TEST(UrRobotSim, AProtectiveStopIsReportedInTheControllersOwnWords) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  auto robot = connectRobot(paramsFor(sim));
  ASSERT_TRUE(robot);
  ASSERT_TRUE(robot->powerOn());
  ASSERT_TRUE(robot->startControl());
  // Near the wrist singularity (|sin q5| = 0.12) a 3 mm move that tilts the tool by 4 degrees needs the
  // wrist joints to accelerate beyond 15 rad/s^2 at 0.04 m/s and 0.5 m/s^2: the controller stops the robot.
  Joints q = defaultCellConfig().scan.startJoints;
  q[4] = 0.12;
  ASSERT_TRUE(robot->moveJ(q, 1.0, 1.5));
  const Pose from = forwardKinematics(q);
  Pose to = from;
  to.linear() = from.linear() * Eigen::AngleAxisd(4.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  to.translation() += from.linear() * Eigen::Vector3d(0.003, 0, 0);
  auto moved = robot->moveL(to, 0.04, 0.5);
  ASSERT_FALSE(moved);
  EXPECT_NE(moved.error().message.find("protective stop"), std::string::npos) << moved.error().message;
  EXPECT_NE(moved.error().message.find("acceleration"), std::string::npos)
      << "the reason the controller gave on the primary interface: " << moved.error().message;
  // The message is still there for whoever reads the controller's messages.
  bool seen = false;
  for (const auto& m : robot->takeMessages())
    if (auto* e = std::get_if<devices::ur::ErrorCodeMessage>(&m.message.body)) seen |= e->reportLevel == 3;
  EXPECT_TRUE(seen);
}

/// The robot's RTDE link runs through a relay the test can silence or cut; the other links are direct.
class UrRobotThroughRelay : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(sim.ready()) << sim.output();
    devices::UrRobotParams params = paramsFor(sim);
    proxy = std::make_unique<test::TcpProxy>("127.0.0.1", static_cast<std::uint16_t>(params.ports.rtde));
    params.ports.rtde = proxy->port();
    robot = connectRobot(params);
    ASSERT_TRUE(robot);
    prepare(*robot, sim);
  }

  /// Starts an asynchronous moveL to the line's end at 40 mm/s and waits until the robot cruises.
  void startLineMove() {
    ASSERT_TRUE(robot->moveL(test::lineEnd(), kLineSpeed, 0.5, true));
    const bool cruising = test::eventually([&] { return std::abs(robot->state().tcpSpeed[1]) > 0.9 * kLineSpeed; });
    ASSERT_TRUE(cruising) << "the move did not start: runtime state "
                          << devices::ur::toString(robot->state().runtimeState) << "; " << robotMessages();
  }

  std::string robotMessages() {
    std::string text;
    for (const auto& m : robot->takeMessages()) {
      if (auto* t = std::get_if<devices::ur::TextMessage>(&m.message.body)) text += t->text + "\n";
      if (auto* e = std::get_if<devices::ur::ErrorCodeMessage>(&m.message.body)) text += e->text + "\n";
      if (auto* r = std::get_if<devices::ur::RuntimeExceptionMessage>(&m.message.body)) text += r->text + "\n";
    }
    return text;
  }

  test::SimProcess sim;
  std::unique_ptr<test::TcpProxy> proxy;
  std::unique_ptr<UrRobot> robot;
};

TEST_F(UrRobotThroughRelay, WatchdogStopsTheRobotWhenTheHostStopsWriting) {
  startLineMove();
  if (HasFatalFailure()) return;

  // The host "dies": its RTDE writes no longer reach the controller (the state stream still comes back).
  proxy->silenceClient();
  auto running = [&] { return robot->state().controlProgramRunning(); };
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (running() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  const UrRobotState halted = robot->state();
  EXPECT_FALSE(halted.controlProgramRunning()) << devices::ur::toString(halted.runtimeState);
  std::this_thread::sleep_for(500ms);
  const UrRobotState later = robot->state();
  const double travelled = (later.T_B_E.translation() - lineStart().translation()).dot(kLineDirection);
  EXPECT_LT(travelled, kLineLength - 0.02) << "the move must not have completed";
  EXPECT_LT(std::abs(later.tcpSpeed[1]), 1e-6);
  std::this_thread::sleep_for(300ms);
  EXPECT_LT((robot->state().T_B_E.translation() - later.T_B_E.translation()).norm(), 1e-6);

  auto wait = robot->waitForMotion(5s);
  ASSERT_FALSE(wait);
  EXPECT_NE(wait.error().message.find("control program stopped"), std::string::npos) << wait.error().message;
  // ... and why, in the controller's words from the primary interface.
  EXPECT_NE(wait.error().message.find("watchdog"), std::string::npos) << wait.error().message;
  auto refused = robot->moveL(lineStart(), 0.1, 0.5);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("not running"), std::string::npos) << refused.error().message;
  EXPECT_NE(refused.error().message.find("watchdog"), std::string::npos) << refused.error().message;
}

TEST(UrRobotSim, MalformedRtdePackagesCloseOnlyThatConnection) {
  test::SimProcess sim;
  ASSERT_TRUE(sim.ready()) << sim.output();
  auto robot = connectRobot(paramsFor(sim));
  ASSERT_TRUE(robot);
  prepare(*robot, sim);
  if (HasFatalFailure()) return;

  (void)robot->takeHistory();
  const std::uint64_t packagesBefore = robot->rtdeHealth().packages;
  Expected<void> streamed;
  std::thread streamer([&] { streamed = streamLine(*robot, 125.0, 0.5); });

  // Each of these is a broken RTDE stream; the controller must close that connection (and only that one).
  const std::vector<std::vector<std::uint8_t>> attacks = {
      {0x00, 0x02, 'V'},                                           // size smaller than the header
      {0x00, 0x05, 'X', 0x00, 0x02},                               // unknown package type
      {0x00, 0x04, 'V', 0x02},                                     // V with a 1-byte payload (needs uint16)
      {0x00, 0x05, 'V', 0x00, 0x02, 0x00, 0x05, 'U', 0x01, 0x00},  // V, then data for a recipe never set up
  };
  int closed = 0;
  for (const auto& bytes : attacks) {
    auto s = devices::TcpSocket::connect("127.0.0.1", static_cast<std::uint16_t>(sim.port("rtde")), 2s);
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_TRUE(s->sendAll(bytes.data(), bytes.size(), 1s));
    // Read until the controller closes: replies to the valid prefix may come first.
    std::uint8_t buf[256];
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline) {
      auto r = s->recvExact(buf, 1, 200ms);
      if (!r && r.error().code == ErrorCode::Io) {
        ++closed;
        break;
      }
    }
  }
  streamer.join();
  EXPECT_EQ(closed, static_cast<int>(attacks.size()));
  ASSERT_TRUE(streamed) << streamed.error().message;

  // The stream went on through the attacks: the line at its speed, within a millimetre of it (how closely
  // servoL follows a line is the first test's). Measured 0.016 mm from it on its own, with or without the
  // sanitizers; 0.28 mm once in a sanitizer run beside the other tests, while the simulated controller
  // started and ended the four connections' threads.
  const test::LineScore line = test::scoreLine(robot->takeHistory());
  std::printf("through the attacks: %.3f mm from the line at most, %.1f mm/s mid-line\n", line.maxCrossTrack * 1e3,
              line.midSpeed * 1e3);
  EXPECT_LT(line.maxCrossTrack, 1e-3);
  EXPECT_NEAR(line.midSpeed, kLineSpeed, 0.02 * kLineSpeed);
  const devices::RtdeHealth health = robot->rtdeHealth();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.reconnects, 0u);
  EXPECT_GT(health.packages - packagesBefore, 1500u);
  EXPECT_LE(health.gaps, 20u) << "cycles skipped by the controller";
  EXPECT_TRUE(robot->state().controlProgramRunning());
}

TEST(UrRobotSim, LaserFiresThroughTheRobotsToolOutputsAndTheSimulatorLogsThePose) {
  const std::filesystem::path truth = std::filesystem::path(LASER_TEST_OUT) / "ur_robot_sim_laser_truth";
  std::filesystem::remove_all(truth);
  std::filesystem::create_directories(truth);
  test::SimProcess sim({"--powered-on", "--truth", truth.string()});
  ASSERT_TRUE(sim.ready()) << sim.output();
  auto robot = connectRobot(paramsFor(sim));
  ASSERT_TRUE(robot);
  prepare(*robot, sim);
  if (HasFatalFailure()) return;

  const CellConfig config = defaultCellConfig();
  devices::RobotIoLaserConfig lc;
  lc.control.host = "127.0.0.1";
  lc.control.port = static_cast<std::uint16_t>(sim.port("laser"));
  lc.control.timeout = 2000ms;
  lc.limits = config.laser.limits;
  lc.maxIoAge = 200ms;  // shared machine
  lc.maxStatusAge = 1000ms;
  std::vector<Pose> firedAt;
  {
    devices::RobotIoLaser laser(*robot, lc);
    LaserParams p = config.laser.defaults;
    p.repetitionRate = 5.0;
    auto set = laser.setParams(p);
    ASSERT_TRUE(set) << set.error().message;
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (!laser.arm() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
    while (!laser.state().armed && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
    ASSERT_TRUE(laser.state().armed) << laser.state().fault;
    for (int i = 0; i < 3 && std::chrono::steady_clock::now() < deadline;) {
      firedAt.push_back(robot->state().T_B_E);
      if (laser.fire()) {
        ++i;
        const std::uint64_t want = static_cast<std::uint64_t>(i);
        while (laser.state().pulseCount < want && std::chrono::steady_clock::now() < deadline) {
          std::this_thread::sleep_for(5ms);
        }
        std::this_thread::sleep_for(250ms);  // 5 Hz
      } else {
        firedAt.pop_back();
        std::this_thread::sleep_for(20ms);
      }
    }
    EXPECT_EQ(laser.state().pulseCount, 3u) << laser.state().fault;
    EXPECT_TRUE(laser.state().fault.empty()) << laser.state().fault;
    ASSERT_TRUE(laser.disarm());
  }
  robot.reset();
  EXPECT_EQ(sim.stop(), 0);

  std::ifstream log(truth / "pulses.jsonl");
  ASSERT_TRUE(log) << "no pulse log";
  std::vector<nlohmann::json> pulses;
  for (std::string line; std::getline(log, line);) pulses.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(pulses.size(), 3u);
  for (std::size_t i = 0; i < pulses.size(); ++i) {
    UrPose v;
    for (int k = 0; k < 6; ++k) v.v[static_cast<std::size_t>(k)] = pulses[i]["pose"][static_cast<std::size_t>(k)];
    const Pose T_B_L = fromUrPose(v);
    const Pose expected = firedAt[i] * config.endEffector.T_E_L;  // the robot stood still while firing
    EXPECT_LT((T_B_L.translation() - expected.translation()).norm(), 1e-5) << "pulse " << i;
    EXPECT_NEAR(pulses[i]["energy_j"].get<double>(), config.laser.defaults.pulseEnergy,
                0.1 * config.laser.defaults.pulseEnergy);
  }
}

TEST_F(UrRobotThroughRelay, DroppedRtdeLinkIsReportedAndReconnectDoesNotResume) {
  startLineMove();
  if (HasFatalFailure()) return;
  proxy->cut();  // the cable is pulled

  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!robot->state().stale && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  const UrRobotState lost = robot->state();
  ASSERT_TRUE(lost.stale);
  EXPECT_FALSE(lost.staleReason.empty());
  auto refused = robot->moveL(lineStart(), 0.1, 0.5);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::Io) << refused.error().message;
  auto noInputs = robot->digitalInputs();
  EXPECT_FALSE(noInputs);

  std::this_thread::sleep_for(500ms);  // the controller's watchdog (10 Hz) stops the program meanwhile
  auto again = robot->reconnect();
  ASSERT_TRUE(again) << again.error().message;
  const UrRobotState back = robot->state();
  EXPECT_FALSE(back.stale) << back.staleReason;
  EXPECT_FALSE(back.controlProgramRunning());
  EXPECT_LT(std::abs(back.tcpSpeed[1]), 1e-6);
  const double travelled = (back.T_B_E.translation() - lineStart().translation()).dot(kLineDirection);
  EXPECT_LT(travelled, kLineLength - 0.05) << "the interrupted move must not have gone on";
  EXPECT_FALSE(robot->moveL(lineStart(), 0.1, 0.5)) << "nothing runs until control is started again";

  auto restarted = robot->startControl();
  ASSERT_TRUE(restarted) << restarted.error().message;
  auto home = robot->moveL(lineStart(), 0.1, 0.5);
  ASSERT_TRUE(home) << home.error().message;
  EXPECT_LT((robot->state().T_B_E.translation() - lineStart().translation()).norm(), 1e-4);
  EXPECT_EQ(robot->rtdeHealth().reconnects, 1u);
}
