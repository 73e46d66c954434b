// UrRobot commands: each one is written into the control program's input registers with a new sequence
// number (docs/ur_control_protocol.md) and followed through its acknowledgement and completion.
#include <cmath>
#include <limits>

#include "devices/ur_robot.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser::devices {

namespace {

using namespace std::chrono_literals;

/// True when sequence number `a` is `b` or was issued after it (sequence numbers wrap from 2^31-1 to 1).
bool reached(std::int32_t a, std::int32_t b) {
  const auto d = static_cast<std::int32_t>(static_cast<std::uint32_t>(a) - static_cast<std::uint32_t>(b));
  return d >= 0;
}

bool allFinite(const std::array<double, 6>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

Expected<void> checkPositive(double value, const char* what, const char* command) {
  if (!std::isfinite(value) || value <= 0) {
    return makeError(ErrorCode::InvalidArgument,
                     std::string(command) + ": " + what + " must be a positive number, got " + std::to_string(value));
  }
  return {};
}

}  // namespace

Expected<void> UrRobot::sendLocked() {
  std::vector<rtde::Value> values;
  values.reserve(3 + ur::kInDoubleCount + 1);
  values.emplace_back(static_cast<std::int32_t>(m_current.id));
  values.emplace_back(m_current.i0);
  values.emplace_back(m_current.i1);
  for (double d : m_current.d) values.emplace_back(d);
  values.emplace_back(m_sequence);
  return m_rtde->send(m_inputRecipe, values);
}

Expected<std::int32_t> UrRobot::issue(const Command& command) {
  std::lock_guard write(m_writeMutex);
  m_current = command;
  m_sequence = m_sequence >= std::numeric_limits<std::int32_t>::max() ? 1 : m_sequence + 1;
  m_issuedAt = std::chrono::steady_clock::now();
  if (auto s = sendLocked(); !s) return tl::unexpected(s.error());
  return m_sequence;
}

Expected<void> UrRobot::requireReady(const char* what) {
  if (!m_controlStarted) {
    return makeError(ErrorCode::DeviceFault, std::string(what) + ": the control program is not started");
  }
  const UrRobotState s = state();
  if (s.stale) return makeError(ErrorCode::Io, std::string(what) + ": " + s.staleReason);
  if (s.protectiveStop())
    return makeError(ErrorCode::DeviceFault, std::string(what) + ": the robot is in a protective stop");
  if (s.safetyMode != ur::SafetyMode::Normal && s.safetyMode != ur::SafetyMode::Reduced) {
    return makeError(ErrorCode::DeviceFault, std::string(what) + ": safety mode " + ur::toString(s.safetyMode));
  }
  if (!s.controlProgramRunning()) {
    // Why it stopped, when the controller said so (e.g. its RTDE watchdog) since the last command.
    const std::string reason = controllerReason();
    return makeError(ErrorCode::DeviceFault,
                     std::string(what) + ": the control program is not running (runtime state " +
                         toString(s.runtimeState) + ")" + (reason.empty() ? "" : ": " + reason));
  }
  return {};
}

std::string UrRobot::controllerReason() {
  std::chrono::steady_clock::time_point since;
  {
    std::lock_guard write(m_writeMutex);
    since = m_issuedAt;
  }
  const auto isViolation = [](const ur::ReceivedMessage& m) {
    const auto* e = std::get_if<ur::ErrorCodeMessage>(&m.message.body);
    return e && e->reportLevel >= 3 && !e->text.empty();
  };
  // The error-code message follows the safety-mode change within a controller cycle or two; a loaded host
  // can hold the primary stream back longer, and the robot stands already, so there is time to wait.
  const auto m = m_primary->findMessage(isViolation, since, 1s);
  return m ? std::get<ur::ErrorCodeMessage>(m->message.body).text : std::string();
}

Expected<void> UrRobot::waitFor(std::int32_t seq, Wait wait, std::chrono::milliseconds timeout, const char* what) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::uint64_t after = state().seq;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      return makeError(ErrorCode::Timeout, std::string(what) + ": not " + (wait == Wait::Ack ? "taken" : "done") +
                                               " by the control program within " + std::to_string(timeout.count()) +
                                               " ms");
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now) + 1ms;
    auto s = waitForState(after, std::min<std::chrono::milliseconds>(left, 200ms));
    if (!s) {
      if (!m_rtde->isConnected()) return makeError(ErrorCode::Io, std::string(what) + ": " + s.error().message);
      continue;
    }
    after = s->seq;
    const bool taken = reached(s->ackSequence, seq);
    if (taken && s->rejectedSequence == seq) {
      return makeError(ErrorCode::InvalidArgument, std::string(what) + ": refused by the control program");
    }
    if (wait == Wait::Ack && taken) return {};
    if (wait == Wait::Done && reached(s->doneSequence, seq)) return {};
    if (s->protectiveStop()) {
      const std::string reason = controllerReason();
      return makeError(ErrorCode::DeviceFault,
                       std::string(what) + ": protective stop" + (reason.empty() ? "" : " (" + reason + ")"));
    }
    if (s->safetyMode != ur::SafetyMode::Normal && s->safetyMode != ur::SafetyMode::Reduced) {
      return makeError(ErrorCode::DeviceFault, std::string(what) + ": safety mode " + ur::toString(s->safetyMode));
    }
    if (!s->controlProgramRunning()) {
      const std::string reason = controllerReason();
      return makeError(ErrorCode::DeviceFault, std::string(what) + ": the control program stopped (runtime state " +
                                                   toString(s->runtimeState) + ")" +
                                                   (reason.empty() ? "" : ": " + reason));
    }
    if (wait == Wait::Done && taken && s->ackSequence != seq) {
      return makeError(ErrorCode::DeviceFault, std::string(what) + ": replaced by a later command");
    }
  }
}

Expected<void> UrRobot::stopControl() {
  if (!m_controlStarted) {
    stopKeepalive();
    return {};
  }
  Expected<void> result;
  {
    std::lock_guard command(m_commandMutex);
    Command c;
    c.id = ur::ControlCommand::StopProgram;
    auto seq = issue(c);
    if (!seq) {
      result = tl::unexpected(seq.error());
    } else {
      // The program acknowledges, stops the robot and ends: STATE goes to STOPPED.
      const auto deadline = std::chrono::steady_clock::now() + m_params.commandTimeout + 2s;
      std::uint64_t after = state().seq;
      result = makeError(ErrorCode::Timeout, "stop program: the control program did not end");
      while (std::chrono::steady_clock::now() < deadline) {
        auto s = waitForState(after, 100ms);
        if (!s) {
          if (!m_rtde->isConnected()) {
            result = makeError(ErrorCode::Io, "stop program: " + s.error().message);
            break;
          }
          continue;
        }
        after = s->seq;
        if (s->runtimeState == RuntimeState::Stopped ||
            (reached(s->doneSequence, *seq) && s->controlState == ur::ControlState::Stopped)) {
          result = {};
          break;
        }
      }
    }
    m_controlStarted = false;
  }
  stopKeepalive();
  return result;
}

Expected<void> UrRobot::moveJ(const std::array<double, 6>& q, double speed, double acceleration, bool async) {
  if (!allFinite(q)) return makeError(ErrorCode::InvalidArgument, "moveJ: the joint target is not finite");
  const JointLimits limits;
  for (std::size_t i = 0; i < 6; ++i) {
    if (q[i] < limits.positionMin[i] || q[i] > limits.positionMax[i]) {
      return makeError(ErrorCode::Unreachable, "moveJ: joint " + std::to_string(i + 1) + " target " +
                                                   std::to_string(q[i]) + " rad is outside its limits");
    }
  }
  if (auto v = checkPositive(speed, "speed", "moveJ"); !v) return v;
  if (auto v = checkPositive(acceleration, "acceleration", "moveJ"); !v) return v;
  Command c;
  c.id = ur::ControlCommand::MoveJ;
  for (std::size_t i = 0; i < 6; ++i) c.d[i] = q[i];
  c.d[6] = speed;
  c.d[7] = acceleration;
  std::int32_t seq = 0;
  {
    std::lock_guard command(m_commandMutex);
    if (auto r = requireReady("moveJ"); !r) return r;
    auto s = issue(c);
    if (!s) return tl::unexpected(s.error());
    seq = *s;
    if (auto a = waitFor(seq, Wait::Ack, m_params.commandTimeout, "moveJ"); !a) return a;
    m_lastAsync = seq;
  }
  if (async) return {};
  return waitForMotion(std::chrono::hours(1));
}

Expected<void> UrRobot::moveL(const Pose& T_B_E, double speed, double acceleration, bool async) {
  const UrPose target = toUrPose(T_B_E);
  if (!allFinite(target.v)) return makeError(ErrorCode::InvalidArgument, "moveL: the target pose is not finite");
  if (auto v = checkPositive(speed, "speed", "moveL"); !v) return v;
  if (auto v = checkPositive(acceleration, "acceleration", "moveL"); !v) return v;
  const UrRobotState now = state();
  if (auto reach = checkReachable(T_B_E, now.q); !reach) {
    return makeError(reach.error().code, "moveL: target " + std::to_string(target.v[0]) + ", " +
                                             std::to_string(target.v[1]) + ", " + std::to_string(target.v[2]) +
                                             " m: " + reach.error().message);
  }
  Command c;
  c.id = ur::ControlCommand::MoveL;
  for (std::size_t i = 0; i < 6; ++i) c.d[i] = target.v[i];
  c.d[6] = speed;
  c.d[7] = acceleration;
  {
    std::lock_guard command(m_commandMutex);
    if (auto r = requireReady("moveL"); !r) return r;
    auto s = issue(c);
    if (!s) return tl::unexpected(s.error());
    if (auto a = waitFor(*s, Wait::Ack, m_params.commandTimeout, "moveL"); !a) return a;
    m_lastAsync = *s;
  }
  if (async) return {};
  return waitForMotion(std::chrono::hours(1));
}

Expected<void> UrRobot::waitForMotion(std::chrono::milliseconds timeout) {
  std::int32_t seq = 0;
  {
    std::lock_guard command(m_commandMutex);
    seq = m_lastAsync;
  }
  if (seq == 0) return {};
  return waitFor(seq, Wait::Done, timeout, "move");
}

Expected<void> UrRobot::servoL(const Pose& T_B_E, double time, double lookahead, double gain) {
  const UrPose target = toUrPose(T_B_E);
  if (!allFinite(target.v)) return makeError(ErrorCode::InvalidArgument, "servoL: the target pose is not finite");
  if (auto v = checkPositive(time, "time", "servoL"); !v) return v;
  if (!(lookahead >= ur::kServoLookaheadMin && lookahead <= ur::kServoLookaheadMax) ||
      !(gain >= ur::kServoGainMin && gain <= ur::kServoGainMax)) {
    return makeError(ErrorCode::InvalidArgument, "servoL: lookahead must be in [0.03, 0.2] s and gain in [100, 2000]");
  }
  Command c;
  c.id = ur::ControlCommand::ServoL;
  for (std::size_t i = 0; i < 6; ++i) c.d[i] = target.v[i];
  c.d[8] = time;
  c.d[9] = lookahead;
  c.d[10] = gain;
  std::lock_guard command(m_commandMutex);
  if (auto r = requireReady("servoL"); !r) return r;
  auto s = issue(c);
  if (!s) return tl::unexpected(s.error());
  return {};
}

Expected<void> UrRobot::speedL(const std::array<double, 6>& twist, double acceleration, double time) {
  if (!allFinite(twist)) return makeError(ErrorCode::InvalidArgument, "speedL: the twist is not finite");
  if (auto v = checkPositive(acceleration, "acceleration", "speedL"); !v) return v;
  if (auto v = checkPositive(time, "time", "speedL"); !v) return v;
  Command c;
  c.id = ur::ControlCommand::SpeedL;
  for (std::size_t i = 0; i < 6; ++i) c.d[i] = twist[i];
  c.d[7] = acceleration;
  c.d[8] = time;
  std::lock_guard command(m_commandMutex);
  if (auto r = requireReady("speedL"); !r) return r;
  auto s = issue(c);
  if (!s) return tl::unexpected(s.error());
  return {};
}

Expected<void> UrRobot::stopL(double deceleration) {
  if (auto v = checkPositive(deceleration, "deceleration", "stopL"); !v) return v;
  Command c;
  c.id = ur::ControlCommand::StopL;
  c.d[7] = deceleration;
  std::int32_t seq = 0;
  {
    std::lock_guard command(m_commandMutex);
    if (auto r = requireReady("stopL"); !r) return r;
    auto s = issue(c);
    if (!s) return tl::unexpected(s.error());
    seq = *s;
    if (auto a = waitFor(seq, Wait::Ack, m_params.commandTimeout, "stopL"); !a) return a;
  }
  const std::array<double, 6> v = state().tcpSpeed;
  const double speed = std::hypot(v[0], v[1], v[2]);
  const auto budget =
      m_params.commandTimeout + std::chrono::milliseconds(static_cast<int>(1000.0 * speed / deceleration));
  return waitFor(seq, Wait::Done, budget, "stopL");
}

Expected<void> UrRobot::setToolDigitalOut(int n, bool value) {
  if (n < 0 || n > 1) {
    return makeError(ErrorCode::InvalidArgument,
                     "tool digital output " + std::to_string(n) + " does not exist (0 or 1)");
  }
  return setDigitalOut(ur::ControlCommand::SetToolDigitalOut, n, value, "set tool digital output");
}

Expected<void> UrRobot::setStandardDigitalOut(int n, bool value) {
  if (n < 0 || n > 7) {
    return makeError(ErrorCode::InvalidArgument, "digital output " + std::to_string(n) + " does not exist (0 to 7)");
  }
  return setDigitalOut(ur::ControlCommand::SetStandardDigitalOut, n, value, "set digital output");
}

Expected<void> UrRobot::setDigitalOut(ur::ControlCommand id, int n, bool value, const char* what) {
  Command c;
  c.id = id;
  c.i0 = n;
  c.i1 = value ? 1 : 0;
  std::lock_guard command(m_commandMutex);
  if (auto r = requireReady(what); !r) return r;
  // Keep the streaming target in the registers: a digital output does not end a servoL/speedL stream.
  {
    std::lock_guard write(m_writeMutex);
    c.d = m_current.d;
  }
  auto s = issue(c);
  if (!s) return tl::unexpected(s.error());
  return waitFor(*s, Wait::Done, m_params.commandTimeout, what);
}

Expected<DigitalInputs> UrRobot::digitalInputs() const {
  const UrRobotState s = state();
  if (s.stale) return makeError(ErrorCode::Io, "robot digital inputs: " + s.staleReason);
  DigitalInputs in;
  in.bits = s.digitalInputs;
  in.controllerTime = s.controllerTime;
  in.seq = s.seq;
  in.receivedAt = s.receivedAt;
  return in;
}

Expected<AnalogInput> UrRobot::analogInput(int n) const {
  if (n < 0 || n > 1)
    return makeError(ErrorCode::InvalidArgument, "analog input " + std::to_string(n) + " does not exist (0 or 1)");
  const UrRobotState s = state();
  if (s.stale) return makeError(ErrorCode::Io, "robot analog input: " + s.staleReason);
  AnalogInput a;
  a.volts = s.analogInputs[static_cast<std::size_t>(n)];
  a.controllerTime = s.controllerTime;
  a.seq = s.seq;
  a.receivedAt = s.receivedAt;
  return a;
}

}  // namespace skinlaser::devices
