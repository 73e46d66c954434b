// The laser, TOF and head-tracker drivers against the simulated cell's servers and ptys, in process:
// the control port, the robot-I/O laser backend end to end, TOF distances versus geometric truth, and
// tracker poses and staleness. Timeouts below are hang guards only; no assertion depends on speed.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "devices/head_tracker.hpp"
#include "devices/laser_control_client.hpp"
#include "devices/robot_io_laser.hpp"
#include "devices/tof10120.hpp"
#include "sim/sim_head.hpp"
#include "sim/sim_head_tracker.hpp"
#include "sim/sim_laser.hpp"
#include "sim/sim_laser_control_server.hpp"
#include "sim/sim_robot.hpp"
#include "sim/sim_robot_io.hpp"
#include "sim/sim_tof.hpp"

using namespace skinlaser;
using namespace skinlaser::sim;
using namespace skinlaser::devices;
using namespace std::chrono_literals;

namespace {
template <class Pred>
bool waitFor(Pred pred, std::chrono::milliseconds timeout = 10000ms) {
  for (auto until = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < until;) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

/// A robot stepped in real time by its own thread, with the laser wired to it and its control port.
struct LaserCell {
  LaserCell() : robot(SimRobotParams{}), laser(robot, laserParams()) {
    auto s = SimLaserControlServer::start(laser, "127.0.0.1", 0);
    EXPECT_TRUE(s.has_value());
    if (s) server = std::move(*s);
    thread = std::thread([this] {
      auto next = std::chrono::steady_clock::now();
      while (!stop) {
        robot.step();
        laser.onCycle(robot.snapshot());
        next += 2ms;
        std::this_thread::sleep_until(next);
        if (std::chrono::steady_clock::now() > next + 100ms) next = std::chrono::steady_clock::now();
      }
    });
  }
  ~LaserCell() {
    stop = true;
    thread.join();
  }
  static SimLaserParams laserParams() {
    SimLaserParams p;
    p.armDelay = 0.1;
    p.energyNoise = 0.005;
    return p;
  }
  LaserControlEndpoint endpoint() const { return {"127.0.0.1", server ? server->port() : std::uint16_t{1}, 2000ms}; }
  RobotIoLaserConfig backendConfig() const {
    RobotIoLaserConfig c;
    c.control = endpoint();
    // Generous limits: the machine is shared and slow; these are not what is under test.
    c.maxIoAge = 1000ms;
    c.maxStatusAge = 3000ms;
    c.feedbackTimeout = 3000ms;
    c.armTimeout = 10000ms;
    return c;
  }
  SimRobot robot;
  SimLaser laser;
  std::unique_ptr<SimLaserControlServer> server;
  std::atomic<bool> stop{false};
  std::thread thread;
};

bool armAndWaitReady(RobotIoLaser& laser) {
  if (!waitFor([&] { return laser.arm().has_value(); })) return false;  // retried until status is fresh
  return waitFor([&] { return laser.state().armed; });
}
}  // namespace

TEST(LaserControl, ClientSetsParametersAndReadsStatus) {
  LaserCell cell;
  LaserControlClient client(cell.endpoint());
  ASSERT_TRUE(client.setParams({0.003, 0.45, 5.0}).has_value());
  auto s = client.status();
  ASSERT_TRUE(s.has_value()) << s.error().message;
  EXPECT_DOUBLE_EQ(s->params.pulseEnergy, 0.45);
  EXPECT_DOUBLE_EQ(s->params.spotDiameter, 0.003);
  EXPECT_DOUBLE_EQ(s->params.repetitionRate, 5.0);
  EXPECT_EQ(s->state, LaserState::Standby);
  EXPECT_TRUE(s->interlockClosed);
  // The status sequence advances with the laser's cycles (the first status may precede the first cycle).
  EXPECT_TRUE(waitFor([&] {
    auto later = client.status();
    return later && later->seq > s->seq;
  }));

  auto refused = client.set(LaserParamKey::EnergyJ, 5.0);  // above the device's 2 J
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, ErrorCode::InvalidArgument);
  EXPECT_NE(refused.error().message.find("ENERGY_J"), std::string::npos) << refused.error().message;
  EXPECT_DOUBLE_EQ(client.status()->params.pulseEnergy, 0.45);  // nothing lost

  cell.laser.setInterlockClosed(false);
  EXPECT_TRUE(waitFor([&] { return !client.status()->interlockClosed; }));
}

TEST(LaserControl, ClientReportsAnUnreachableLaser) {
  LaserControlClient client({"127.0.0.1", 1, 300ms});
  auto s = client.status();
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::Io);
}

TEST(RobotIoLaser, FiresOnePulseWithMeasuredEnergyOnlyWhenReady) {
  LaserCell cell;
  SimRobotIo io(cell.robot);
  RobotIoLaser laser(io, cell.backendConfig());
  auto early = laser.fire();
  ASSERT_FALSE(early.has_value());
  EXPECT_NE(early.error().message.find("not armed"), std::string::npos) << early.error().message;
  EXPECT_FALSE(laser.arm().has_value());  // no confirmed parameters yet

  ASSERT_TRUE(laser.setParams({0.004, 0.6, 1.0}).has_value());
  ASSERT_TRUE(armAndWaitReady(laser)) << laser.state().fault;
  const auto ready = laser.state();
  EXPECT_TRUE(ready.emissionIndicator);
  EXPECT_TRUE(ready.interlockClosed);
  EXPECT_TRUE(ready.fault.empty()) << ready.fault;

  ASSERT_TRUE(laser.fire().has_value());
  auto again = laser.fire();  // the first pulse's feedback is not seen yet, or 1 Hz is not respected
  ASSERT_FALSE(again.has_value());
  ASSERT_TRUE(waitFor([&] { return laser.state().pulseCount >= 1; })) << laser.state().fault;
  const auto s = laser.state();
  EXPECT_EQ(s.pulseCount, 1u);
  EXPECT_NEAR(s.lastPulseEnergy, 0.6, 0.6 * 0.05);
  EXPECT_TRUE(s.fault.empty()) << s.fault;
  ASSERT_EQ(cell.laser.pulses().size(), 1u);
  EXPECT_NEAR(cell.laser.pulses()[0].energy, s.lastPulseEnergy, 1e-9);
  // The backend times the feedback on the controller clock: the pulse cycle or shortly after.
  EXPECT_GE(s.lastPulseTime, cell.laser.pulses()[0].time - 1e-9);
  EXPECT_LE(s.lastPulseTime, cell.laser.pulses()[0].time + 0.05);

  auto tooSoon = laser.fire();
  const double controllerNow = io.digitalInputs()->controllerTime;  // no older than what fire() used
  if (controllerNow - s.lastPulseTime < 1.0) {
    ASSERT_FALSE(tooSoon.has_value());
    EXPECT_NE(tooSoon.error().message.find("repetition rate"), std::string::npos) << tooSoon.error().message;
  }
  ASSERT_TRUE(waitFor([&] { return laser.fire().has_value(); }));  // after 1 s it is accepted again
  ASSERT_TRUE(waitFor([&] { return laser.state().pulseCount >= 2; })) << laser.state().fault;
  EXPECT_EQ(cell.laser.counters().refused(), 0u);  // the host never sent an edge the laser had to refuse

  ASSERT_TRUE(laser.disarm().has_value());
  EXPECT_TRUE(waitFor([&] { return !laser.state().armed && cell.laser.state() == LaserState::Standby; }));
  EXPECT_FALSE(laser.fire().has_value());
}

TEST(RobotIoLaser, ParameterEditWhileArmedDisarms) {
  LaserCell cell;
  SimRobotIo io(cell.robot);
  RobotIoLaser laser(io, cell.backendConfig());
  ASSERT_TRUE(laser.setParams({0.004, 0.6, 10.0}).has_value());
  ASSERT_TRUE(armAndWaitReady(laser));
  ASSERT_TRUE(laser.setParams({0.004, 0.5, 10.0}).has_value());
  EXPECT_TRUE(waitFor([&] { return cell.laser.state() == LaserState::Standby && !laser.state().armed; }));
  EXPECT_FALSE(laser.fire().has_value());
  EXPECT_DOUBLE_EQ(cell.laser.status().params.pulseEnergy, 0.5);
  // A rejected edit also disarms and leaves the laser's set unchanged.
  ASSERT_TRUE(armAndWaitReady(laser));
  auto bad = laser.setParams({0.004, std::nan(""), 10.0});
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("pulse energy"), std::string::npos);
  EXPECT_TRUE(waitFor([&] { return cell.laser.state() == LaserState::Standby; }));
  EXPECT_DOUBLE_EQ(cell.laser.status().params.pulseEnergy, 0.5);
  EXPECT_EQ(cell.laser.counters().pulses, 0u);
}

TEST(RobotIoLaser, FaultsDisarmAndLatch) {
  LaserCell cell;
  SimRobotIo io(cell.robot);
  RobotIoLaser laser(io, cell.backendConfig());
  ASSERT_TRUE(laser.setParams({0.004, 0.6, 10.0}).has_value());

  // Interlock opens while armed: the laser drops READY, the backend latches a fault.
  ASSERT_TRUE(armAndWaitReady(laser));
  cell.laser.setInterlockClosed(false);
  ASSERT_TRUE(waitFor([&] { return !laser.state().fault.empty(); }));
  EXPECT_FALSE(laser.fire().has_value());
  EXPECT_FALSE(laser.arm().has_value());  // latched until cleared
  cell.laser.setInterlockClosed(true);
  laser.clearFault();

  // Energy drift x1.3 (SAFETY R18): at most the one pulse, then STANDBY.
  cell.laser.setEnergyGain(1.3);
  ASSERT_TRUE(armAndWaitReady(laser)) << laser.state().fault;
  ASSERT_TRUE(laser.fire().has_value());
  ASSERT_TRUE(waitFor([&] { return !laser.state().fault.empty(); }));
  EXPECT_NE(laser.state().fault.find("deviates"), std::string::npos) << laser.state().fault;
  EXPECT_TRUE(waitFor([&] { return cell.laser.state() == LaserState::Standby; }));
  EXPECT_EQ(cell.laser.counters().pulses, 1u);
  cell.laser.setEnergyGain(1.0);
  laser.clearFault();

  // An emission nobody commanded (the footswitch line driven behind the backend's back).
  ASSERT_TRUE(armAndWaitReady(laser)) << laser.state().fault;
  cell.robot.setToolDigitalOut(0, true);
  ASSERT_TRUE(waitFor([&] { return !laser.state().fault.empty(); }));
  EXPECT_NE(laser.state().fault.find("without a fire command"), std::string::npos) << laser.state().fault;
  EXPECT_TRUE(waitFor([&] { return cell.laser.state() == LaserState::Standby; }));
}

TEST(RobotIoLaser, StalledRobotIoWhileArmedFaults) {
  auto cell = std::make_unique<LaserCell>();
  SimRobotIo io(cell->robot);
  auto config = cell->backendConfig();
  config.maxIoAge = 200ms;
  RobotIoLaser laser(io, config);
  ASSERT_TRUE(laser.setParams({0.004, 0.6, 10.0}).has_value());
  ASSERT_TRUE(armAndWaitReady(laser));
  cell->stop = true;  // the controller stops cycling: inputs freeze
  cell->thread.join();
  cell->thread = std::thread([] {});
  ASSERT_TRUE(waitFor([&] { return !laser.state().fault.empty(); }));
  EXPECT_NE(laser.state().fault.find("stale"), std::string::npos) << laser.state().fault;
  EXPECT_FALSE(laser.state().armed);
  EXPECT_FALSE(laser.fire().has_value());
}

namespace {
/// A tilted plane through (0, 0, 0.3) in the head frame: each TOF beam meets it at its own distance.
struct TiltedPlane {
  Eigen::Vector3d point{0.0, 0.0, 0.3};
  Eigen::Vector3d normal = Eigen::Vector3d(0.4, -0.1, -1.0).normalized();
  TriangleMesh mesh() const {
    const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
    TriangleMesh m;
    const std::array<Eigen::Vector3d, 4> corners = {point + u + v, point - u + v, point - u - v, point + u - v};
    for (const auto& c : corners) m.vertices.push_back(c.cast<float>());
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
  }
  /// Analytic distance along the ray (metres), as the truth the driver's readings must match.
  double distance(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    return normal.dot(point - o) / normal.dot(d);
  }
};
}  // namespace

TEST(SimTof, DriverReadsDistancesMatchingTheGeometry) {
  const TiltedPlane plane;
  auto raycaster = std::make_shared<const MeshRaycaster>(plane.mesh());
  // Head 2 cm to the side and slightly turned; flange at a pose of its own: truth uses both.
  const Pose T_B_H = makePose(rotZ(0.05), {0.02, 0.0, 0.0});
  const Pose T_B_E = makePose(rotY(0.03), {0.01, -0.01, 0.0});
  std::atomic<bool> far{false};
  const Pose farAway = makePose(Eigen::Matrix3d::Identity(), {0, 0, 5.0});
  SimTofParams params;
  params.noiseSigma = 0.002;
  auto sim = SimTof::start(
      raycaster, [&] { return far ? farAway * T_B_H : T_B_H; }, [&] { return T_B_E; }, params);
  ASSERT_TRUE(sim.has_value()) << sim.error().message;

  std::vector<std::unique_ptr<Tof10120>> drivers;
  for (int i = 0; i < 3; ++i) {
    auto d = Tof10120::open({.device = (*sim)->devicePath(i), .staleAfter = 300ms});
    ASSERT_TRUE(d.has_value()) << d.error().message;
    drivers.push_back(std::move(*d));
  }
  for (int i = 0; i < 3; ++i) {
    const auto& s = params.sensors[static_cast<std::size_t>(i)];
    const Pose T_H_E = T_B_H.inverse() * T_B_E;
    const double truth = plane.distance(T_H_E * s.position, (T_H_E.linear() * s.direction).normalized());
    ASSERT_NEAR(*(*sim)->trueDistance(i, T_B_H, T_B_E), truth, 1e-6);  // the BVH agrees with the algebra
    // Average ten readings with distinct sequence numbers (each a new line).
    double sum = 0;
    std::uint64_t lastSeq = 0;
    for (int n = 0; n < 10; ++n) {
      ASSERT_TRUE(waitFor([&] { return drivers[static_cast<std::size_t>(i)]->latest().seq > lastSeq; }));
      const auto r = drivers[static_cast<std::size_t>(i)]->latest();
      ASSERT_EQ(r.status, TofStatus::Valid) << i;
      EXPECT_NEAR(r.distance, truth, 5 * params.noiseSigma + 0.0005) << i;  // 5 sigma + 0.5 mm rounding
      sum += r.distance;
      lastSeq = r.seq;
    }
    EXPECT_NEAR(sum / 10, truth, 3 * params.noiseSigma / std::sqrt(10.0) + 0.0005) << i;
    std::printf("TOF %d: truth %.4f m, mean of 10 readings %.4f m\n", i, truth, sum / 10);
  }
  const double spread = std::abs(drivers[1]->latest().distance - drivers[2]->latest().distance);
  EXPECT_GT(spread, 0.01);  // the tilt is seen: the sensors do not all read the same

  // Nothing within range: the sensor's 2000 mm, which the driver reports as out of range.
  far = true;
  auto& d0 = *drivers[0];
  const auto seqFar = d0.latest().seq;
  ASSERT_TRUE(waitFor([&] { return d0.latest().seq > seqFar + 1 && d0.latest().status == TofStatus::OutOfRange; }));
  EXPECT_FALSE(d0.latest().known());
  far = false;

  // Fault injection: stuck value, garbage, stale.
  (*sim)->setFault(1, TofFault::Stuck, 321);
  ASSERT_TRUE(waitFor([&] { return drivers[1]->latest().known() && drivers[1]->latest().distance == 0.321; }));
  (*sim)->setFault(2, TofFault::Garbage);
  ASSERT_TRUE(waitFor([&] { return drivers[2]->counters().garbageLines + drivers[2]->counters().invalid >= 3; }));
  ASSERT_TRUE(waitFor([&] { return !drivers[2]->latest().known(); }));
  (*sim)->setFault(0, TofFault::Stale);
  ASSERT_TRUE(waitFor([&] { return d0.latest().status == TofStatus::Stale; }));
  (*sim)->setFault(0, TofFault::None);
  ASSERT_TRUE(waitFor([&] { return d0.latest().status == TofStatus::Valid; }));
}

TEST(HeadTracker, ClientReceivesPosesAndDetectsStaleness) {
  const auto t0 = std::chrono::steady_clock::now();
  auto cellTime = [t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const Pose T0 = makePose(rotZ(0.4) * rotX(-0.2), {0.6, 0.05, 0.3});
  SimHead head(T0);
  auto tracker = SimHeadTracker::start([&] { return head.pose(cellTime()); }, {.port = 0, .rate = 120.0});
  ASSERT_TRUE(tracker.has_value()) << tracker.error().message;
  HeadTrackerClient client({.port = (*tracker)->port(), .maxAge = 250ms});
  ASSERT_TRUE(waitFor([&] { return client.latest().fresh(); })) << client.lastError();
  auto s = client.latest();
  EXPECT_LT((s.T_B_H.translation() - T0.translation()).norm(), 1e-12);
  EXPECT_LT(rotationAngleBetween(s.T_B_H, T0), 1e-9);
  EXPECT_DOUBLE_EQ(s.confidence, 1.0);

  // A scripted 10 mm jump shows up exactly; confidence is passed through.
  const Pose jump = makePose(rotY(0.05), {0.0, 0.0, 0.01});
  head.addJump({cellTime(), jump});
  (*tracker)->setConfidence(0.3);
  ASSERT_TRUE(waitFor([&] { return client.latest().confidence == 0.3; }));
  s = client.latest();
  EXPECT_LT((s.T_B_H.translation() - (jump * T0).translation()).norm(), 1e-12);
  const std::uint64_t seqBefore = s.seq;
  ASSERT_TRUE(waitFor([&] { return client.latest().seq > seqBefore + 5; }));

  // The stream stops: the last pose ages out and is reported stale, never as current.
  (*tracker)->setPaused(true);
  ASSERT_TRUE(waitFor([&] { return client.latest().stale; }));
  s = client.latest();
  EXPECT_TRUE(s.valid);
  EXPECT_FALSE(s.fresh());
  EXPECT_GT(std::chrono::steady_clock::now() - s.receivedAt, 250ms);
  (*tracker)->setPaused(false);
  ASSERT_TRUE(waitFor([&] { return client.latest().fresh(); }));

  // Repeated sequence numbers are rejected, so the sample goes stale although lines keep coming.
  const auto rejected = client.counters().rejected;
  (*tracker)->setRepeatSequence(true);
  ASSERT_TRUE(waitFor([&] { return client.counters().rejected > rejected + 10 && client.latest().stale; }));
  (*tracker)->setRepeatSequence(false);
  ASSERT_TRUE(waitFor([&] { return client.latest().fresh(); }));
}

TEST(HeadTracker, ClientReconnectsAfterTheTrackerRestarts) {
  SimHead head(Pose::Identity());
  auto first = SimHeadTracker::start([&] { return head.pose(0); }, {.port = 0});
  ASSERT_TRUE(first.has_value());
  const std::uint16_t port = (*first)->port();
  HeadTrackerClient client({.port = port, .maxAge = 250ms, .reconnectPeriod = 50ms});
  ASSERT_TRUE(waitFor([&] { return client.latest().fresh(); }));
  first->reset();
  ASSERT_TRUE(waitFor([&] { return client.latest().stale; }));
  auto second = SimHeadTracker::start([&] { return head.pose(0); }, {.port = port});
  ASSERT_TRUE(second.has_value()) << second.error().message;
  ASSERT_TRUE(waitFor([&] { return client.latest().fresh(); })) << client.lastError();  // seq restarted at 1
  EXPECT_GE(client.counters().connects, 2u);
}
