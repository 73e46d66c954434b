#include "sim/primary_server.hpp"

#include <cmath>

#include "devices/ur_primary_client.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser::sim {

namespace ur = devices::ur;
using devices::TcpListener;
using devices::TcpSocket;

namespace {

constexpr double kStatePeriod = 0.1;  // s of controller time: the 10 Hz primary/secondary stream
constexpr std::chrono::milliseconds kAcceptPoll{100};
constexpr std::chrono::milliseconds kPollSlice{5};
constexpr std::chrono::milliseconds kSendTimeout{1000};

std::uint8_t jointMode(RobotMode mode) {
  switch (mode) {
    case RobotMode::PowerOff:
    case RobotMode::Disconnected:
    case RobotMode::NoController:
      return ur::kJointModePowerOff;
    case RobotMode::Booting:
    case RobotMode::ConfirmSafety:
      return ur::kJointModeBooting;
    case RobotMode::Running:
    case RobotMode::Backdrive:
      return ur::kJointModeRunning;
    default:
      return ur::kJointModeIdle;
  }
}

}  // namespace

ur::RobotState primaryRobotState(const RobotSnapshot& s, const ProgramStatus& program) {
  ur::RobotState state;
  ur::RobotModeData m;
  m.timestamp = static_cast<std::uint64_t>(std::llround(std::max(0.0, s.time) * 1e6));
  m.realRobotConnected = true;  // as URSim reports it
  m.realRobotEnabled = true;
  m.robotPowerOn = s.robotMode == RobotMode::PowerOn || s.robotMode == RobotMode::Idle ||
                   s.robotMode == RobotMode::Running || s.robotMode == RobotMode::Backdrive;
  m.emergencyStopped =
      s.safetyMode == SafetyMode::SystemEmergencyStop || s.safetyMode == SafetyMode::RobotEmergencyStop;
  m.protectiveStopped = s.safetyMode == SafetyMode::ProtectiveStop;
  m.programRunning = program.state == ProgramRunState::Playing;
  m.programPaused = program.state == ProgramRunState::Paused;
  m.robotMode = static_cast<ur::RobotMode>(static_cast<std::int32_t>(s.robotMode));
  m.controlMode = 0;  // position control
  m.targetSpeedFraction = s.targetSpeedFraction;
  m.speedScaling = s.speedScaling;
  m.targetSpeedFractionLimit = 1.0;
  state.robotMode = m;

  ur::JointData j;
  j.qActual = s.q;
  j.qTarget = s.qTarget;
  j.qdActual = s.qd;
  for (std::size_t i = 0; i < 6; ++i) {
    j.current[i] = 0.0f;  // the simulator models no motor currents or temperatures
    j.voltage[i] = m.robotPowerOn ? 48.0f : 0.0f;
    j.motorTemperature[i] = 30.0f;
    j.microTemperature[i] = 35.0f;
    j.jointMode[i] = jointMode(s.robotMode);
  }
  state.joints = j;

  ur::CartesianInfo c;
  c.tcpPose = toUrPose(s.tcp).v;
  c.tcpOffset = s.tcpOffset;
  state.cartesian = c;

  const DhParams dh = DhParams::ur5();
  ur::KinematicsInfo k;
  k.checksum.fill(0xFFFFFFFFu);  // URSim's value: no calibration
  k.dhTheta = dh.thetaOffset;
  k.dhA = dh.a;
  k.dhD = dh.d;
  k.dhAlpha = dh.alpha;
  k.calibrationStatus = 0;
  state.kinematics = k;
  return state;
}

ur::RobotMessage versionMessage(const ControllerInfo& info, std::uint64_t timestampUs) {
  ur::VersionMessage v;
  v.projectName = "URControl";
  v.major = info.major;
  v.minor = info.minor;
  v.bugfix = info.bugfix;
  v.build = info.build;
  v.buildDate = info.buildDate;
  return ur::RobotMessage{timestampUs, -2, v};
}

Expected<std::unique_ptr<PrimaryServer>> PrimaryServer::start(const std::string& host, std::uint16_t port,
                                                              SimRobot& robot, ScriptHost& scripts, bool secondary) {
  auto listener = TcpListener::listen(host, port);
  if (!listener) return tl::unexpected(listener.error());
  std::unique_ptr<PrimaryServer> server(new PrimaryServer(robot, scripts, secondary));
  server->m_clients.start(std::move(*listener), [s = server.get()](TcpSocket socket) { s->serve(std::move(socket)); },
                          {.acceptPoll = kAcceptPoll});
  return server;
}

PrimaryServer::PrimaryServer(SimRobot& robot, ScriptHost& scripts, bool secondary)
    : m_robot(robot), m_scripts(scripts), m_secondary(secondary) {}

PrimaryServer::~PrimaryServer() {
  stop();
}

void PrimaryServer::stop() {
  m_clients.stop();
}

void PrimaryServer::serve(TcpSocket socket) {
  ControllerMessages& messages = m_scripts.messages();
  auto subscription = m_secondary ? nullptr : messages.subscribe();
  RobotSnapshot snapshot = m_robot.snapshot();
  messages.noteControllerTime(snapshot.time);
  auto send = [&](const std::vector<std::uint8_t>& bytes) {
    return socket.sendAll(bytes.data(), bytes.size(), kSendTimeout).has_value();
  };
  if (!send(ur::encodeRobotMessage(versionMessage(m_scripts.info(), messages.controllerTimeUs())))) return;
  ScriptStreamParser parser;
  double nextStateTime = -1.0;
  std::uint8_t buffer[4096];
  while (!m_clients.stopping()) {
    auto n = ur::receiveAvailable(socket, buffer, sizeof(buffer), kPollSlice);
    if (!n) return;  // the client closed the connection
    if (*n > 0) {
      for (const auto& item : parser.feed(std::string_view(reinterpret_cast<const char*>(buffer), *n))) {
        m_scripts.submit(item);
      }
    }
    snapshot = m_robot.snapshot();
    messages.noteControllerTime(snapshot.time);
    if (snapshot.time >= nextStateTime) {
      if (!send(ur::encodeRobotState(primaryRobotState(snapshot, m_scripts.status())))) return;
      nextStateTime = (std::floor(snapshot.time / kStatePeriod + 1e-9) + 1.0) * kStatePeriod;
    }
    if (subscription) {
      for (const auto& message : subscription->take()) {
        if (!send(ur::encodeRobotMessage(message))) return;
      }
    }
  }
}

}  // namespace skinlaser::sim
