#include "worker/cell_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "devices/rtde_client.hpp"
#include "devices/ur_robot.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser::app {

namespace {

std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", metres * 1e3);
  return text;
}

}  // namespace

CellMonitorParams cellMonitorParams(const CellConfig& config, const std::array<std::string, 3>& simulatedTofDevices) {
  const devices::UrRobotParams robot = devices::urRobotParams(config, config.sim.portOffset);
  CellMonitorParams p;
  p.robotHost = robot.host;
  p.rtdePort = robot.ports.rtde;
  p.laser.host = config.laser.controlHost;
  p.laser.port = static_cast<std::uint16_t>(config.laser.controlPort + config.sim.portOffset);
  for (std::size_t i = 0; i < 3; ++i) {
    const TofSensorConfig& sensor = config.endEffector.tof[i];
    p.tofDevices[i] = sensor.simulated() ? simulatedTofDevices[i] : sensor.device;
  }
  p.tofLimits.ratedMax = config.endEffector.tof[0].rangeMax;
  p.safety = config.safety;
  return p;
}

std::array<double, 3> zoneReadings(const std::array<devices::TofReading, 3>& readings) {
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const devices::TofReading& r = readings[i];
    out[i] = r.known()                                    ? r.distance
             : r.status == devices::TofStatus::OutOfRange ? std::numeric_limits<double>::infinity()
                                                          : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

std::string describe(const RobotReport& robot) {
  if (!robot.connected) return "not connected: " + robot.error;
  if (robot.stale) return "no fresh state: " + robot.error;
  return std::string(devices::ur::toString(robot.mode)) + ", safety " + devices::ur::toString(robot.safety) +
         ", program " + devices::ur::toString(robot.runtime);
}

std::string describe(const LaserReport& laser) {
  if (!laser.connected || !laser.status) return "not connected: " + laser.error;
  std::string text = devices::toString(laser.status->state);
  if (!laser.status->interlockClosed) text += ", interlock open";
  if (!laser.status->fault.empty()) text += ", latched: " + laser.status->fault;
  return text;
}

std::string describe(const TofReport& tof) {
  std::string text = std::string(toString(tof.zone)) + " (TOF ";
  for (std::size_t i = 0; i < 3; ++i) {
    const double d = tof.zoneReadings[i];
    text += (i ? " / " : "") + (std::isnan(d) ? std::string("?") : std::isinf(d) ? std::string("far") : mm(d));
  }
  return text + " mm)";
}

bool isNormal(const RobotReport& robot) {
  return robot.connected && !robot.stale &&
         (robot.safety == devices::ur::SafetyMode::Normal || robot.safety == devices::ur::SafetyMode::Reduced);
}

bool isNormal(const LaserReport& laser) {
  return laser.status && laser.status->state == devices::LaserState::Standby && laser.status->fault.empty();
}

bool isNormal(const TofReport& tof) {
  return std::none_of(tof.zoneReadings.begin(), tof.zoneReadings.end(), [](double d) { return std::isnan(d); });
}

struct CellMonitor::Devices {
  std::unique_ptr<devices::RtdeClient> rtde;
  std::chrono::steady_clock::time_point rtdeRetry{};
  devices::LaserControlClient laser;
  std::array<std::unique_ptr<devices::Tof10120>, 3> tof;
  std::array<std::chrono::steady_clock::time_point, 3> tofRetry{};
};

CellMonitor::CellMonitor(CellMonitorParams params) : m_params(std::move(params)) {
  m_thread = std::thread([this] { run(); });
}

CellMonitor::~CellMonitor() {
  {
    std::lock_guard lock(m_wakeMutex);
    m_stop = true;
  }
  m_wake.notify_all();
  if (m_thread.joinable()) m_thread.join();
}

CellReport CellMonitor::report() const {
  std::lock_guard lock(m_mutex);
  return m_report;
}

void CellMonitor::run() {
  Devices d{.laser = devices::LaserControlClient(m_params.laser)};
  while (!m_stop) {
    const auto now = std::chrono::steady_clock::now();
    CellReport r = report();
    pollRobot(d, r, now);
    if (m_stop) break;
    pollLaser(d, r);
    if (m_stop) break;
    pollTof(d, r, now);
    ++r.polls;
    {
      std::lock_guard lock(m_mutex);
      m_report = r;
    }
    std::unique_lock lock(m_wakeMutex);
    m_wake.wait_until(lock, now + m_params.period, [this] { return m_stop.load(); });
  }
}

void CellMonitor::pollRobot(Devices& d, CellReport& r, std::chrono::steady_clock::time_point now) {
  RobotReport& robot = r.robot;
  if (d.rtde && !d.rtde->isConnected()) {
    robot.error = "the RTDE link dropped: " + d.rtde->health().reason;
    d.rtde.reset();
    d.rtdeRetry = now + m_params.retryPeriod;
  }
  if (!d.rtde) {
    robot.connected = false;
    robot.stale = true;
    if (now < d.rtdeRetry) return;
    d.rtdeRetry = now + m_params.retryPeriod;
    const std::string where = "RTDE " + m_params.robotHost + ":" + std::to_string(m_params.rtdePort) + ": ";
    devices::RtdeClientParams rp;
    rp.connectTimeout = std::chrono::milliseconds(1000);
    auto client = devices::RtdeClient::connect(m_params.robotHost, static_cast<std::uint16_t>(m_params.rtdePort), rp);
    if (!client) {
      robot.error = where + client.error().message;
      return;
    }
    auto recipe = (*client)->setupOutputs(
        {devices::kModeOutputs[0], devices::kModeOutputs[1], devices::kModeOutputs[2], "actual_TCP_pose"},
        std::min(m_params.rtdeFrequency, (*client)->maxFrequency()));
    if (!recipe) {
      robot.error = where + recipe.error().message;
      return;
    }
    if (auto started = (*client)->start(); !started) {
      robot.error = where + started.error().message;
      return;
    }
    d.rtde = std::move(*client);
  }
  robot.connected = true;
  const devices::RtdeReading reading = d.rtde->latest();
  robot.stale = reading.stale || !reading.state;
  robot.error = robot.stale ? (reading.staleReason.empty() ? "no state yet" : reading.staleReason) : "";
  if (!reading.state) return;
  const devices::RtdeState& s = *reading.state;
  const devices::UrModes modes = devices::modesOf(s);
  robot.mode = modes.robot;
  robot.safety = modes.safety;
  robot.runtime = modes.runtime;
  if (auto pose = s.get<devices::rtde::Vector6d>("actual_TCP_pose")) robot.T_B_E = fromUrPose(UrPose{*pose});
}

void CellMonitor::pollLaser(Devices& d, CellReport& r) {
  auto status = d.laser.status();
  r.laser.connected = status.has_value();
  if (status) {
    r.laser.status = *status;
    r.laser.error.clear();
  } else {
    r.laser.status.reset();
    r.laser.error = "laser control " + m_params.laser.host + ":" + std::to_string(m_params.laser.port) + ": " +
                    status.error().message;
  }
}

void CellMonitor::pollTof(Devices& d, CellReport& r, std::chrono::steady_clock::time_point now) {
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string& device = m_params.tofDevices[i];
    std::string& error = r.tof.errors[i];
    if (device.empty()) {
      r.tof.readings[i] = {};
      error = "no device";
      continue;
    }
    if (!d.tof[i] && now >= d.tofRetry[i]) {
      d.tofRetry[i] = now + m_params.retryPeriod;
      devices::Tof10120Options options;
      options.device = device;
      options.staleAfter = m_params.tofStaleAfter;
      options.limits = m_params.tofLimits;
      auto opened = devices::Tof10120::open(options);
      if (opened) {
        d.tof[i] = std::move(*opened);
      } else {
        error = opened.error().message;
      }
    }
    if (!d.tof[i]) {
      r.tof.readings[i] = {};
      continue;
    }
    r.tof.readings[i] = d.tof[i]->latest();
    error = d.tof[i]->lastError();
  }
  r.tof.zoneReadings = zoneReadings(r.tof.readings);
  r.tof.zone = classifyZone(r.tof.zoneReadings, m_params.safety);
}

}  // namespace skinlaser::app
