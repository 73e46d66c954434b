// SimRobot: power and safety modes, the program lifecycle, the RTDE watchdog, I/O and registers.
// Motion commands and the control cycle are in sim_robot_control.cpp, the motions in sim_robot_motion.cpp.
#include "sim/sim_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "devices/realtime_thread.hpp"
#include "pipeline/ur_pose.hpp"
#include "sim_robot_impl.hpp"

namespace skinlaser::sim {
namespace {

const char* modeName(RobotMode m) {
  switch (m) {
    case RobotMode::PowerOff:
      return "POWER_OFF";
    case RobotMode::PowerOn:
      return "POWER_ON";
    case RobotMode::Idle:
      return "IDLE";
    case RobotMode::Running:
      return "RUNNING";
    default:
      return "NOT_RUNNING";
  }
}

}  // namespace

SimRobot::Impl::Impl(const SimRobotParams& p) : params(p) {
  if (!(params.controlRate > 0) || !std::isfinite(params.controlRate)) params.controlRate = 500.0;
  dt = 1.0 / params.controlRate;
  arm.dh = params.dh;
  arm.limits = params.limits;
  q = params.home;
  robotMode = params.startPoweredOn ? RobotMode::Running : RobotMode::PowerOff;
}

bool SimRobot::Impl::atRest() const {
  return std::all_of(qd.begin(), qd.end(), [](double v) { return v == 0.0; });
}

bool SimRobot::Impl::steady() const {
  return atRest() && !pending && (!motion || motion->holding());
}

std::string SimRobot::Impl::motionBlocker() const {
  if (robotMode != RobotMode::Running) return std::string("robot mode is ") + modeName(robotMode) + " (needs RUNNING)";
  if (safetyMode != SafetyMode::Normal && safetyMode != SafetyMode::Reduced) {
    return safetyMode == SafetyMode::ProtectiveStop ? "the robot is in a protective stop" : "safety mode is not NORMAL";
  }
  if (!programRunning) return "no program is running";
  return {};
}

void SimRobot::Impl::emit(ControllerEvent::Kind kind, std::string text) {
  events.push_back(ControllerEvent{kind, std::move(text)});
}

void SimRobot::Impl::enterProtectiveStop(const std::string& reason) {
  if (safetyMode != SafetyMode::ProtectiveStop) {
    safetyMode = SafetyMode::ProtectiveStop;
    protectiveStopAt = now();
    emit(ControllerEvent::Kind::ProtectiveStop, reason);
  }
  pending.reset();
  brake(hardDecel());
  if (programRunning) stopProgram(RuntimeState::Paused);  // UR pauses the program on a protective stop
}

void SimRobot::Impl::stopProgram(RuntimeState state) {
  programRunning = false;
  runtimeState = state;
  watchdog = {};  // UR removes every watchdog when the program stops
  pending.reset();
  if (!motion || !motion->isStop()) brake(hardDecel());
}

void SimRobot::Impl::brake(double decel) {
  if (atRest()) {
    motion.reset();
    braking = false;
    return;
  }
  setMotion(detail::makeJointBrake(decel), true);
}

void SimRobot::Impl::setMotion(std::unique_ptr<detail::Motion> m, bool isBrake) {
  motion = std::move(m);
  braking = isBrake;
}

SimRobot::SimRobot(const SimRobotParams& params) : m_impl(std::make_unique<Impl>(params)) {}
SimRobot::~SimRobot() = default;

std::string SimRobot::enterRealtime() const {
  return devices::enterRealtime(m_impl->params.realtimePriority);
}

double SimRobot::controlPeriod() const {
  return m_impl->dt;
}

void SimRobot::step(bool catchingUp) {
  m_impl->run([&] {
    m_impl->step(catchingUp);
    m_impl->recent[m_impl->seq % kRecentCycles] = m_impl->snapshot();
  });
}

RobotSnapshot SimRobot::snapshot() const {
  std::lock_guard lock(m_impl->mutex);
  return m_impl->snapshot();
}

std::optional<RobotSnapshot> SimRobot::snapshotOfCycle(std::uint64_t seq) const {
  std::lock_guard lock(m_impl->mutex);
  if (seq > m_impl->seq || m_impl->seq - seq >= kRecentCycles) return std::nullopt;
  const RobotSnapshot& s = m_impl->recent[seq % kRecentCycles];
  if (s.seq != seq) return std::nullopt;
  return s;
}

Expected<void> SimRobot::powerOn() {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (s.robotMode == RobotMode::PowerOff) {
      s.robotMode = RobotMode::PowerOn;
      s.modeReadyAt = s.now() + s.params.powerOnDuration;
      s.emit(ControllerEvent::Kind::Info, "Powering on");
    }
    return {};
  });
}

Expected<void> SimRobot::powerOff() {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (s.programRunning || s.runtimeState != RuntimeState::Stopped) s.stopProgram(RuntimeState::Stopped);
    s.motion.reset();  // brakes engage: a category 0 stop
    s.braking = false;
    s.pending.reset();
    s.qd = {};
    s.qdd = {};
    s.twist = {};
    s.brakeReleaseRequested = false;
    if (s.robotMode != RobotMode::PowerOff) s.emit(ControllerEvent::Kind::Info, "Powering off");
    s.robotMode = RobotMode::PowerOff;
    return {};
  });
}

Expected<void> SimRobot::brakeRelease() {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (s.robotMode == RobotMode::PowerOff) {
      return makeError(ErrorCode::InvalidArgument, "brake release: the robot is powered off (power on first)");
    }
    if (s.robotMode == RobotMode::Running || s.brakeReleaseRequested) return {};
    s.brakeReleaseRequested = true;
    if (s.robotMode == RobotMode::Idle) s.modeReadyAt = s.now() + s.params.brakeReleaseDuration;
    s.emit(ControllerEvent::Kind::Info, "Brake releasing");
    return {};
  });
}

Expected<void> SimRobot::unlockProtectiveStop() {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (s.safetyMode != SafetyMode::ProtectiveStop) return {};
    if (s.now() - s.protectiveStopAt < s.params.protectiveStopHold - 1e-9) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "Cannot unlock protective stop until %gs after occurrence. Always inspect cause of protective "
                    "stop before unlocking",
                    s.params.protectiveStopHold);
      return makeError(ErrorCode::InvalidArgument, buf);
    }
    if (!s.atRest())
      return makeError(ErrorCode::InvalidArgument, "unlock protective stop: the robot is still stopping");
    s.safetyMode = SafetyMode::Normal;
    s.emit(ControllerEvent::Kind::Info, "Protective stop released");
    return {};
  });
}

void SimRobot::protectiveStop(const std::string& reason) {
  m_impl->run([&] { m_impl->enterProtectiveStop(reason); });
}

void SimRobot::setSpeedSlider(double fraction) {
  m_impl->run([&] {
    if (!std::isfinite(fraction)) {
      m_impl->emit(ControllerEvent::Kind::Warning, "speed slider: ignored a value that is not finite");
      return;
    }
    m_impl->slider = std::clamp(fraction, 0.0, 1.0);
    if (m_impl->steady()) m_impl->scaling = m_impl->slider;  // ramped only while moving
  });
}

void SimRobot::setProgramRunning(bool running) {
  m_impl->run([&] {
    Impl& s = *m_impl;
    if (!running) {
      if (s.programRunning || s.runtimeState != RuntimeState::Stopped) s.stopProgram(RuntimeState::Stopped);
      return;
    }
    if (s.programRunning) return;
    if (s.robotMode != RobotMode::Running ||
        (s.safetyMode != SafetyMode::Normal && s.safetyMode != SafetyMode::Reduced)) {
      s.emit(ControllerEvent::Kind::Error, std::string("cannot start the program: robot mode ") +
                                               modeName(s.robotMode) +
                                               (s.safetyMode == SafetyMode::ProtectiveStop ? ", protective stop" : ""));
      return;
    }
    s.programRunning = true;
    s.runtimeState = RuntimeState::Playing;
  });
}

Expected<void> SimRobot::setTcpOffset(const std::array<double, 6>& tcpOffset) {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    for (double v : tcpOffset) {
      if (!std::isfinite(v)) return makeError(ErrorCode::InvalidArgument, "set_tcp: the pose is not finite");
    }
    if (!s.steady()) return makeError(ErrorCode::InvalidArgument, "set_tcp: refused while the robot moves");
    s.tcpOffset = tcpOffset;
    s.arm.T_E_T = fromUrPose(UrPose{tcpOffset});
    return {};
  });
}

void SimRobot::setWatchdog(const std::string& inputName, double minFrequency) {
  m_impl->run([&] {
    Impl& s = *m_impl;
    if (!std::isfinite(minFrequency) || minFrequency <= 0 || inputName.empty()) {
      s.watchdog = {};
      s.emit(ControllerEvent::Kind::Warning, "rtde_set_watchdog: disabled (frequency must be > 0 and a name given)");
      return;
    }
    const bool reporting = s.watchdog.readerReporting;
    const double polled = s.watchdog.readerPolled;
    s.watchdog = Impl::Watchdog{true, inputName, 1.0 / minFrequency, s.now()};
    s.watchdog.readerReporting = reporting;
    s.watchdog.readerPolled = polled;
  });
}

void SimRobot::noteInputWritten(const std::string& inputName) {
  std::lock_guard lock(m_impl->mutex);
  if (m_impl->watchdog.armed && inputName == m_impl->watchdog.input) m_impl->watchdog.lastWrite = m_impl->now();
}

void SimRobot::noteInputsPolled(bool connected) {
  std::lock_guard lock(m_impl->mutex);
  Impl::Watchdog& w = m_impl->watchdog;
  const double t = m_impl->now();
  // A reader that was not scheduled for half a period: the machine stalled, and the host with it.
  if (connected && w.readerReporting && w.armed && t - w.readerPolled > 0.5 * w.period)
    w.graceUntil = std::max(w.graceUntil, t + w.period);
  w.readerReporting = connected;
  w.readerPolled = t;
}

void SimRobot::setEventSink(std::function<void(const ControllerEvent&)> sink) {
  std::lock_guard lock(m_impl->mutex);
  m_impl->sink = std::move(sink);
}

}  // namespace skinlaser::sim
