// UrRobot: connection, recipes, state, power and the control program's life cycle. The commands are in
// ur_robot_commands.cpp.
#include "devices/ur_robot.hpp"

#include <utility>

#include "devices/realtime_thread.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser::devices {

namespace {

using namespace std::chrono_literals;

std::string outputRegister(const ur::ControlScriptParams& script, int index) {
  return ur::registerName("output_int_register_", script.registerOffset, index);
}

}  // namespace

UrModes modesOf(const RtdeState& s) {
  UrModes m;
  if (auto v = s.get<std::int32_t>(kModeOutputs[0])) m.robot = static_cast<ur::RobotMode>(*v);
  if (auto v = s.get<std::int32_t>(kModeOutputs[1])) m.safety = static_cast<ur::SafetyMode>(*v);
  if (auto v = s.get<std::uint32_t>(kModeOutputs[2])) m.runtime = static_cast<RuntimeState>(*v);
  return m;
}

UrRobotParams urRobotParams(const CellConfig& config, int portOffset) {
  UrRobotParams p;
  p.host = config.robot.host;
  p.ports = config.robot.ports;
  p.ports.dashboard += portOffset;
  p.ports.primary += portOffset;
  p.ports.secondary += portOffset;
  p.ports.rtde += portOffset;
  p.rtdeFrequency = config.robot.rtdeFrequency;
  p.script.watchdogMinFrequency = config.robot.rtdeWatchdogMinFrequency;
  p.keepaliveFrequency = std::max(100.0, 5.0 * config.robot.rtdeWatchdogMinFrequency);
  p.realtimePriority = config.robot.realtimePriority;
  p.maxStateAge = std::chrono::milliseconds(
      std::max<std::int64_t>(1, static_cast<std::int64_t>(config.safety.maxRobotStateAge * 1000.0 + 0.5)));
  return p;
}

Expected<std::unique_ptr<UrRobot>> UrRobot::connect(const UrRobotParams& params) {
  if (auto v = ur::validate(params.script); !v) return tl::unexpected(v.error());
  if (params.realtimePriority < 0 || params.realtimePriority > kMaxRealtimePriority) {
    return makeError(ErrorCode::InvalidArgument,
                     "robot real-time priority must be in [0, 99], got " + std::to_string(params.realtimePriority));
  }
  if (!(params.keepaliveFrequency > params.script.watchdogMinFrequency) || params.keepaliveFrequency > 1000.0) {
    return makeError(ErrorCode::InvalidArgument, "robot keepalive frequency must exceed the watchdog frequency (" +
                                                     std::to_string(params.script.watchdogMinFrequency) +
                                                     " Hz) and be at most 1000 Hz");
  }
  const auto where = [&](const char* what, int port) {
    return std::string("robot ") + what + " at " + params.host + ":" + std::to_string(port) + ": ";
  };
  ur::DashboardOptions dashboardOptions;
  dashboardOptions.connectTimeout = params.connectTimeout;
  auto dashboard =
      ur::DashboardClient::connect(params.host, static_cast<std::uint16_t>(params.ports.dashboard), dashboardOptions);
  if (!dashboard) {
    return makeError(dashboard.error().code, where("dashboard", params.ports.dashboard) + dashboard.error().message);
  }
  ur::PrimaryClientOptions primaryOptions;
  primaryOptions.connectTimeout = params.connectTimeout;
  // The primary interface, not the secondary: only the primary sends the robot messages (runtime
  // exceptions, protective-stop reasons); both accept URScript.
  auto primary =
      ur::PrimaryClient::connect(params.host, static_cast<std::uint16_t>(params.ports.primary), primaryOptions);
  if (!primary) {
    return makeError(primary.error().code, where("primary interface", params.ports.primary) + primary.error().message);
  }
  RtdeClientParams rtdeParams;
  rtdeParams.connectTimeout = params.connectTimeout;
  rtdeParams.historyCapacity = params.historyCapacity;
  rtdeParams.realtimePriority = params.realtimePriority;
  // The client's own gap check at least as lenient as maxStateAge at the highest rate; toState() then
  // applies maxStateAge itself, whatever the rate.
  rtdeParams.stalePeriods =
      std::max(2.0, std::chrono::duration<double>(params.maxStateAge).count() * rtde::kESeriesMaxFrequency);
  auto rtde = RtdeClient::connect(params.host, static_cast<std::uint16_t>(params.ports.rtde), rtdeParams);
  if (!rtde) return makeError(rtde.error().code, where("RTDE", params.ports.rtde) + rtde.error().message);

  std::unique_ptr<UrRobot> robot(new UrRobot(params, std::move(*dashboard), std::move(*primary), std::move(*rtde)));
  if (auto s = robot->setupRtde(); !s)
    return makeError(s.error().code, where("RTDE", params.ports.rtde) + s.error().message);
  return robot;
}

UrRobot::UrRobot(UrRobotParams params, std::unique_ptr<ur::DashboardClient> dashboard,
                 std::unique_ptr<ur::PrimaryClient> primary, std::unique_ptr<RtdeClient> rtde)
    : m_params(std::move(params)),
      m_dashboard(std::move(dashboard)),
      m_primary(std::move(primary)),
      m_rtde(std::move(rtde)) {}

Expected<void> UrRobot::setupRtde() {
  std::vector<std::string> outputs = {"timestamp",
                                      "actual_q",
                                      "actual_qd",
                                      "actual_TCP_pose",
                                      "target_TCP_pose",
                                      "actual_TCP_speed",
                                      "robot_mode",
                                      "safety_mode",
                                      "safety_status_bits",
                                      "robot_status_bits",
                                      "runtime_state",
                                      "speed_scaling",
                                      "actual_digital_input_bits",
                                      "actual_digital_output_bits",
                                      "standard_analog_input0",
                                      "standard_analog_input1"};
  for (int i = 0; i < ur::kOutIntCount; ++i) outputs.push_back(outputRegister(m_params.script, i));
  auto recipe = m_rtde->setupOutputs(outputs, m_params.rtdeFrequency);
  if (!recipe) return tl::unexpected(recipe.error());
  m_outputs = *recipe;

  // The sequence register goes last (docs/ur_control_protocol.md, handshake step 1).
  const int off = m_params.script.registerOffset;
  std::vector<std::string> inputs = {ur::registerName("input_int_register_", off, ur::kInIntCommand),
                                     ur::registerName("input_int_register_", off, ur::kInIntArg0),
                                     ur::registerName("input_int_register_", off, ur::kInIntArg1)};
  for (int i = 0; i < ur::kInDoubleCount; ++i) {
    inputs.push_back(ur::registerName("input_double_register_", off, ur::kInDoubleFirst + i));
  }
  inputs.push_back(ur::registerName("input_int_register_", off, ur::kInIntSequence));
  auto id = m_rtde->setupInputs(inputs);
  if (!id) return tl::unexpected(id.error());
  m_inputRecipe = *id;
  if (auto s = m_rtde->start(); !s) return s;
  // Connected means state is flowing: wait for the first package.
  if (auto first = m_rtde->waitForState(0, m_params.connectTimeout); !first) {
    return makeError(ErrorCode::Timeout, "no state package after starting the stream: " + first.error().message);
  }
  return {};
}

UrRobot::~UrRobot() {
  if (m_controlStarted) {
    // Best effort: end the program so the robot is left standing with nothing running.
    m_params.commandTimeout = std::min(m_params.commandTimeout, std::chrono::milliseconds(500));
    if (!stopControl() && m_dashboard) (void)m_dashboard->stop();
  }
  stopKeepalive();
  m_rtde.reset();
  m_primary.reset();
  m_dashboard.reset();
}

rtde::ControllerVersion UrRobot::controllerVersion() const {
  return m_rtde->controllerVersion();
}
double UrRobot::stateFrequency() const {
  return m_rtde->outputFrequency();
}
RtdeHealth UrRobot::rtdeHealth() const {
  return m_rtde->health();
}
std::vector<ur::ReceivedMessage> UrRobot::takeMessages() {
  return m_primary->takeMessages();
}
bool UrRobot::controlRunning() const {
  return m_controlStarted && state().controlProgramRunning();
}

UrRobotState UrRobot::toState(const RtdeState& s, const RtdeReading* reading) const {
  UrRobotState out;
  out.seq = s.seq;
  out.controllerTime = s.controllerTime;
  out.receivedAt = s.receivedAt;
  if (reading) {
    out.stale = reading->stale;
    out.staleReason = reading->staleReason;
  } else {
    out.stale = false;
  }
  if (!out.stale && std::chrono::steady_clock::now() - s.receivedAt > m_params.maxStateAge) {
    out.stale = true;
    out.staleReason = "the newest robot state is older than " + std::to_string(m_params.maxStateAge.count()) + " ms";
  }
  const auto vec = [&](const char* name) { return s.get<rtde::Vector6d>(name).value_or(rtde::Vector6d{}); };
  out.T_B_E = fromUrPose(UrPose{vec("actual_TCP_pose")});
  out.target_T_B_E = fromUrPose(UrPose{vec("target_TCP_pose")});
  out.q = vec("actual_q");
  out.qd = vec("actual_qd");
  out.tcpSpeed = vec("actual_TCP_speed");
  const UrModes modes = modesOf(s);
  out.robotMode = modes.robot;
  out.safetyMode = modes.safety;
  out.safetyStatusBits = s.get<std::uint32_t>("safety_status_bits").value_or(0);
  out.robotStatusBits = s.get<std::uint32_t>("robot_status_bits").value_or(0);
  out.runtimeState = modes.runtime;
  out.speedScaling = s.get<double>("speed_scaling").value_or(0.0);
  out.digitalInputs = s.get<std::uint64_t>("actual_digital_input_bits").value_or(0);
  out.digitalOutputs = s.get<std::uint64_t>("actual_digital_output_bits").value_or(0);
  out.analogInputs = {s.get<double>("standard_analog_input0").value_or(0.0),
                      s.get<double>("standard_analog_input1").value_or(0.0)};
  const auto reg = [&](int i) { return s.get<std::int32_t>(outputRegister(m_params.script, i)).value_or(0); };
  out.controlState = static_cast<ur::ControlState>(reg(ur::kOutIntState));
  out.ackSequence = reg(ur::kOutIntAckSequence);
  out.doneSequence = reg(ur::kOutIntDoneSequence);
  out.rejectedSequence = reg(ur::kOutIntRejectedSequence);
  out.heartbeat = reg(ur::kOutIntHeartbeat);
  out.protocol = reg(ur::kOutIntProtocol);
  return out;
}

UrRobotState UrRobot::state() const {
  const RtdeReading r = m_rtde->latest();
  if (!r.state) {
    UrRobotState none;
    none.staleReason = r.staleReason.empty() ? "no robot state received yet" : r.staleReason;
    return none;
  }
  return toState(*r.state, &r);
}

Expected<UrRobotState> UrRobot::waitForState(std::uint64_t afterSeq, std::chrono::milliseconds timeout) const {
  auto s = m_rtde->waitForState(afterSeq, timeout);
  if (!s) return tl::unexpected(s.error());
  return toState(*s, nullptr);
}

std::vector<UrRobotState> UrRobot::takeHistory() {
  std::vector<UrRobotState> out;
  for (const RtdeState& s : m_rtde->takeHistory()) out.push_back(toState(s, nullptr));
  return out;
}

Expected<void> UrRobot::powerOn(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto mode = m_dashboard->robotMode();
  if (!mode) return tl::unexpected(mode.error());
  if (*mode != ur::RobotMode::Running) {
    if (*mode != ur::RobotMode::Idle) {
      if (auto p = m_dashboard->powerOn(timeout); !p) return p;
    }
    if (auto b = m_dashboard->brakeRelease(timeout); !b) return b;
  }
  // The dashboard answers before the RTDE stream shows the new mode (on a busy host by several packages):
  // wait until the state shows it too, so that the next command judges the mode the robot is in.
  for (;;) {
    const UrRobotState now = state();
    if (!now.stale && now.robotMode == ur::RobotMode::Running) return {};
    if (std::chrono::steady_clock::now() >= deadline) {
      return makeError(ErrorCode::Timeout, std::string("power on: the robot state still reports mode ") +
                                               ur::toString(now.robotMode) + (now.stale ? " (stale)" : ""));
    }
    (void)waitForState(now.seq, std::chrono::milliseconds(100));
  }
}

Expected<void> UrRobot::unlockProtectiveStop() {
  return m_dashboard->unlockProtectiveStop();
}

Expected<void> UrRobot::startControl() {
  std::lock_guard command(m_commandMutex);
  const UrRobotState now = state();
  if (now.stale) return makeError(ErrorCode::Io, "cannot start the control program: " + now.staleReason);
  if (now.robotMode != ur::RobotMode::Running) {
    return makeError(ErrorCode::DeviceFault, std::string("cannot start the control program: robot mode is ") +
                                                 ur::toString(now.robotMode) + " (power on and release the brakes)");
  }
  if (now.safetyMode != ur::SafetyMode::Normal && now.safetyMode != ur::SafetyMode::Reduced) {
    return makeError(ErrorCode::DeviceFault,
                     std::string("cannot start the control program: safety mode is ") + ur::toString(now.safetyMode));
  }
  {
    // NOOP with the current sequence number: the program takes it as already acknowledged.
    std::lock_guard write(m_writeMutex);
    m_current = Command{};
    if (auto s = sendLocked(); !s) return s;
  }
  startKeepalive();
  auto program = ur::controlScript(m_params.script);
  if (!program) return tl::unexpected(program.error());
  (void)m_primary->takeMessages();
  if (auto s = m_primary->sendScript(*program); !s) {
    stopKeepalive();
    return s;
  }
  const auto deadline = std::chrono::steady_clock::now() + m_params.startTimeout;
  std::optional<std::int32_t> firstBeat;
  std::uint64_t seq = now.seq;
  while (std::chrono::steady_clock::now() < deadline) {
    for (const ur::ReceivedMessage& m : m_primary->takeMessages()) {
      if (const auto* e = std::get_if<ur::RuntimeExceptionMessage>(&m.message.body)) {
        stopKeepalive();
        return makeError(ErrorCode::DeviceFault, "the controller rejected the control program: line " +
                                                     std::to_string(e->line) + ": " + e->text);
      }
    }
    auto s = waitForState(seq, 100ms);
    if (!s) continue;
    seq = s->seq;
    if (s->controlProgramRunning() && s->controlState == ur::ControlState::Ready && s->ackSequence == m_sequence) {
      if (!firstBeat) {
        firstBeat = s->heartbeat;
      } else if (s->heartbeat != *firstBeat) {
        m_controlStarted = true;
        return {};
      }
    }
  }
  stopKeepalive();
  return makeError(ErrorCode::Timeout, "the control program did not report READY within " +
                                           std::to_string(m_params.startTimeout.count()) + " ms of its upload");
}

Expected<void> UrRobot::reconnect() {
  std::lock_guard command(m_commandMutex);
  stopKeepalive();
  m_controlStarted = false;
  const RtdeReading before = m_rtde->latest();
  if (auto r = m_rtde->reconnect(); !r) return r;
  if (auto first = m_rtde->waitForState(before.state ? before.state->seq : 0, m_params.connectTimeout); !first) {
    return makeError(ErrorCode::Timeout, "no state package after reconnecting: " + first.error().message);
  }
  return {};
}

std::string UrRobot::scheduling() const {
  std::lock_guard lock(m_keepaliveMutex);
  return "keepalive " + m_keepaliveScheduling + ", state reader " + m_rtde->readerScheduling();
}

void UrRobot::startKeepalive() {
  stopKeepalive();
  {
    std::lock_guard lock(m_keepaliveMutex);
    m_keepaliveStop = false;
  }
  m_keepalive = std::thread([this] { keepaliveLoop(); });
}

void UrRobot::stopKeepalive() {
  {
    std::lock_guard lock(m_keepaliveMutex);
    m_keepaliveStop = true;
  }
  m_keepaliveWake.notify_all();
  if (m_keepalive.joinable()) m_keepalive.join();
}

void UrRobot::keepaliveLoop() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / m_params.keepaliveFrequency));
  auto next = std::chrono::steady_clock::now();
  const std::string scheduling = enterRealtime(m_params.realtimePriority);
  std::unique_lock lock(m_keepaliveMutex);
  m_keepaliveScheduling = scheduling;
  while (!m_keepaliveStop) {
    next += period;
    if (m_keepaliveWake.wait_until(lock, next, [this] { return m_keepaliveStop; })) break;
    lock.unlock();
    {
      std::lock_guard write(m_writeMutex);
      (void)sendLocked();  // a failed send shows as stale state (the link is down)
    }
    lock.lock();
    const auto now = std::chrono::steady_clock::now();
    if (now - next > 10 * period) next = now;  // descheduled for long: do not burst to catch up
  }
}

}  // namespace skinlaser::devices
