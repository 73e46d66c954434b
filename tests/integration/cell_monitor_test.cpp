// The console's cell monitor against the simulated cell (`skinlaser sim` in its own process), through the
// same sockets and serial devices it would use in the clinic: the robot's modes over RTDE, the laser's
// state over its control port, the three TOF sensors over their (pseudo-terminal) serial lines. When the
// cell goes away every device is reported lost and the zone falls to danger; when a cell comes back on the
// same ports the monitor finds the robot and the laser again by itself.
#include "worker/cell_monitor.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <sstream>

#include "eventually.hpp"
#include "sim_process.hpp"

using namespace skinlaser;
using namespace std::chrono_literals;

namespace {

std::array<std::string, 3> tofDevices(const test::SimProcess& sim) {
  std::array<std::string, 3> out;
  std::istringstream in(sim.endpoint("tof"));  // "/dev/pts/a,/dev/pts/b,/dev/pts/c"
  for (std::string& d : out) std::getline(in, d, ',');
  return out;
}

app::CellMonitorParams paramsFor(const test::SimProcess& sim) {
  CellConfig config = defaultCellConfig();
  config.sim.portOffset = sim.portOffset();
  app::CellMonitorParams params = app::cellMonitorParams(config, tofDevices(sim));
  params.retryPeriod = 200ms;
  return params;
}

bool allKnown(const app::TofReport& tof) {
  for (const double d : tof.zoneReadings)
    if (std::isnan(d)) return false;
  return true;
}

}  // namespace

TEST(CellMonitor, ParamsComeFromTheConfigWithThePortOffset) {
  CellConfig config = defaultCellConfig();
  config.sim.portOffset = 300;
  config.endEffector.tof[1].device = "/dev/ttyUSB1";
  const auto p = app::cellMonitorParams(config, {"/dev/pts/7", "/dev/pts/8", "/dev/pts/9"});
  EXPECT_EQ(p.rtdePort, 30004 + 300);
  EXPECT_EQ(p.laser.host, "127.0.0.1");
  EXPECT_EQ(p.laser.port, 30200 + 300);
  config.laser.controlHost = "laser.cell.local";
  config.laser.controlPort = 4000;
  const auto own = app::cellMonitorParams(config, {"/dev/pts/7", "/dev/pts/8", "/dev/pts/9"});
  EXPECT_EQ(own.laser.host, "laser.cell.local") << "the laser has its own address, not the robot's";
  EXPECT_EQ(own.laser.port, 4000 + 300);
  EXPECT_EQ(p.tofDevices[0], "/dev/pts/7");
  EXPECT_EQ(p.tofDevices[1], "/dev/ttyUSB1") << "a sensor's own device wins over the simulated one";
  EXPECT_EQ(p.tofDevices[2], "/dev/pts/9");
}

TEST(CellMonitor, ZoneReadingsTreatAnythingButADistanceAsUnknown) {
  std::array<devices::TofReading, 3> r;
  r[0].status = devices::TofStatus::Valid;
  r[0].distance = 0.125;
  r[1].status = devices::TofStatus::OutOfRange;
  r[2].status = devices::TofStatus::Stale;
  r[2].distance = 0.125;  // an old distance must not count
  const auto z = app::zoneReadings(r);
  EXPECT_DOUBLE_EQ(z[0], 0.125);
  EXPECT_TRUE(std::isinf(z[1]) && z[1] > 0);
  EXPECT_TRUE(std::isnan(z[2]));
  app::TofReport tof;
  tof.zoneReadings = z;
  EXPECT_EQ(app::describe(tof).find("(TOF 125 / far / ? mm)") != std::string::npos, true) << app::describe(tof);
}

TEST(CellMonitor, ReportsTheSimulatedCellAndLosesItWhenItStops) {
  auto sim = std::make_unique<test::SimProcess>();
  ASSERT_TRUE(sim->ready()) << sim->output();
  const app::CellMonitorParams params = paramsFor(*sim);
  app::CellMonitor monitor(params);

  ASSERT_TRUE(test::eventually(
      [&] {
        const app::CellReport r = monitor.report();
        return r.robot.connected && !r.robot.stale && r.laser.status && allKnown(r.tof);
      },
      30s))
      << "robot: " << app::describe(monitor.report().robot) << "; laser: " << app::describe(monitor.report().laser)
      << "; zone: " << app::describe(monitor.report().tof) << " (" << monitor.report().tof.errors[0] << ")";
  app::CellReport r = monitor.report();
  // The simulated robot starts powered off with its brakes on, in normal safety mode, no program running.
  EXPECT_EQ(r.robot.mode, devices::ur::RobotMode::PowerOff) << app::describe(r.robot);
  EXPECT_EQ(r.robot.safety, devices::ur::SafetyMode::Normal);
  EXPECT_EQ(r.robot.runtime, devices::ur::RuntimeState::Stopped);
  EXPECT_GT(r.robot.T_B_E.translation().norm(), 0.1) << "the flange pose was not read";
  EXPECT_EQ(r.laser.status->state, devices::LaserState::Standby) << app::describe(r.laser);
  EXPECT_TRUE(r.laser.status->fault.empty()) << r.laser.status->fault;
  EXPECT_TRUE(app::isNormal(r.robot) && app::isNormal(r.laser) && app::isNormal(r.tof));
  for (const devices::TofReading& t : r.tof.readings) {
    EXPECT_TRUE(t.status == devices::TofStatus::Valid || t.status == devices::TofStatus::OutOfRange)
        << devices::toString(t.status);
  }
  const std::uint64_t polls = r.polls;
  EXPECT_TRUE(test::eventually([&] { return monitor.report().polls >= polls + 3; }, 10s)) << "the polling stopped";

  // The cell goes away: every device is lost, with the reason, and the unknown distances mean danger.
  sim->stop();
  ASSERT_TRUE(test::eventually(
      [&] {
        const app::CellReport lost = monitor.report();
        return !lost.robot.connected && !lost.laser.connected && lost.tof.zone == SafetyZone::Danger;
      },
      20s))
      << "robot: " << app::describe(monitor.report().robot) << "; laser: " << app::describe(monitor.report().laser)
      << "; zone: " << app::describe(monitor.report().tof);
  r = monitor.report();
  EXPECT_FALSE(r.robot.error.empty());
  EXPECT_FALSE(app::isNormal(r.robot) || app::isNormal(r.laser) || app::isNormal(r.tof));
  EXPECT_NE(app::describe(r.laser).find("not connected"), std::string::npos) << app::describe(r.laser);
  EXPECT_NE(app::describe(r.tof).find("danger"), std::string::npos) << app::describe(r.tof);

  // A cell on the same ports again (the offset follows the test's process id): found without a restart.
  sim = std::make_unique<test::SimProcess>();
  ASSERT_TRUE(sim->ready()) << sim->output();
  if (paramsFor(*sim).rtdePort != params.rtdePort) GTEST_SKIP() << "the new cell took other ports";
  EXPECT_TRUE(test::eventually(
      [&] {
        const app::CellReport back = monitor.report();
        return back.robot.connected && !back.robot.stale && back.laser.status.has_value();
      },
      30s))
      << "robot: " << app::describe(monitor.report().robot) << "; laser: " << app::describe(monitor.report().laser);
}
