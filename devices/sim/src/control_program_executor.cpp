#include "control_program_executor.hpp"

#include <chrono>

#include "pipeline/ur_pose.hpp"

namespace skinlaser::sim {

namespace ur = devices::ur;

namespace {

constexpr std::int32_t kHeartbeatWrap = 1000000000;

bool canRunProgram(const RobotSnapshot& s) {
  return s.robotMode == RobotMode::Running &&
         (s.safetyMode == SafetyMode::Normal || s.safetyMode == SafetyMode::Reduced);
}

std::string describe(const RobotSnapshot& s) {
  return "robot mode " + std::string(ur::toString(static_cast<ur::RobotMode>(s.robotMode))) + ", safety mode " +
         ur::toString(static_cast<ur::SafetyMode>(static_cast<int>(s.safetyMode)));
}

}  // namespace

// The program's globals (see the script text): what the main loop and the motion threads share.
struct ControlProgramExecutor::State {
  Motion motion = Motion::None;
  std::uint64_t issuedCycle = 0;  // cycle a move/stop was commanded (completion is judged after it)
  bool moveJoint = false;
  Joints moveQ{};
  Pose movePose = Pose::Identity();
  double moveV = 0, moveA = 0;
  std::int32_t moveSeq = 0;
  Pose servoPose = Pose::Identity();
  double servoT = 0, servoLookahead = 0, servoGain = 0;
  Twist speedXd{};
  double speedA = 0, speedT = 0, speedUpdatedAt = 0;
  double stopDeceleration = 0;
  std::int32_t stopSeq = 0;
  std::int32_t ack = 0, done = 0, rejected = 0, heartbeat = 0;
};

ControlProgramExecutor::ControlProgramExecutor(SimRobot& robot, ControllerMessages& messages,
                                               const ur::ControlScriptParams& params, std::string scriptText)
    : m_robot(robot), m_messages(messages), m_params(params), m_script(std::move(scriptText)) {}

ControlProgramExecutor::~ControlProgramExecutor() {
  stop();
}

Expected<void> ControlProgramExecutor::start() {
  const RobotSnapshot s = m_robot.snapshot();
  if (!canRunProgram(s)) {
    return makeError(ErrorCode::Unsupported, "the robot cannot run a program: " + describe(s));
  }
  m_running = true;
  m_robot.setProgramRunning(true);
  m_thread = std::thread([this] { run(); });
  return {};
}

void ControlProgramExecutor::stop() {
  m_stop = true;
  if (m_thread.joinable()) m_thread.join();
}

void ControlProgramExecutor::setPaused(bool paused) {
  m_paused = paused;
}

double ControlProgramExecutor::in(const RobotSnapshot& s, int index) const {
  return s.io.inputDoubleRegister[static_cast<std::size_t>(m_params.registerOffset + ur::kInDoubleFirst + index)];
}

std::int32_t ControlProgramExecutor::inInt(const RobotSnapshot& s, int index) const {
  return s.io.inputIntRegister[static_cast<std::size_t>(m_params.registerOffset + index)];
}

void ControlProgramExecutor::halt() {
  m_robot.stopL(ur::kStopProgramDeceleration);
  m_robot.setProgramRunning(false);
  m_running = false;
}

void ControlProgramExecutor::fail(const std::string& statement, const std::string& needle, const Error& error) {
  m_messages.publishRuntimeException(ur::scriptLineOf(m_script, needle), 1,
                                     std::string(ur::kControlProgramName) + ": " + statement + ": " + error.message);
  halt();
}

void ControlProgramExecutor::run() {
  (void)m_robot.enterRealtime();  // the cell reports the controller's scheduling (its control loop's)
  const double period = m_robot.controlPeriod();
  const auto poll = std::chrono::microseconds(static_cast<long>(std::max(100.0, std::min(1000.0, period * 0.25e6))));
  // The program's first statements: the watchdog, then the registers it starts from.
  m_robot.setWatchdog(ur::registerName("input_int_register_", m_params.registerOffset, ur::kInIntCommand),
                      m_params.watchdogMinFrequency);
  RobotSnapshot s = m_robot.snapshot();
  const std::uint64_t startCycle = s.seq;
  State st;
  st.ack = inInt(s, ur::kInIntSequence);
  st.done = st.ack;
  m_messages.publishText(std::string(ur::kControlProgramName) + " v1 started");
  bool wasPaused = false;
  for (;;) {
    if (m_stop) {
      halt();
      return;
    }
    const bool pausedNow = m_paused;
    if (pausedNow != wasPaused) {
      if (pausedNow) {
        m_robot.stopL(ur::kStopProgramDeceleration);
      } else {
        resume(m_robot.snapshot(), st);
      }
      wasPaused = pausedNow;
    }
    if (s.seq > startCycle + 1 && !s.programRunning) {  // stopped by the controller (e.g. the watchdog)
      m_running = false;
      return;
    }
    if (!pausedNow) {
      if (!canRunProgram(s)) {
        m_messages.publishText(std::string(ur::kControlProgramName) + " halted: " + describe(s));
        halt();
        return;
      }
      if (!cycle(s, st)) return;
    }
    // Wait for the next control cycle (sync()).
    const std::uint64_t last = s.seq;
    for (;;) {
      if (m_stop) break;
      s = m_robot.snapshot();
      if (s.seq != last) break;
      std::this_thread::sleep_for(poll);
    }
  }
}

bool ControlProgramExecutor::cycle(const RobotSnapshot& s, State& st) {
  // Motion threads: a move reports done when the robot is at rest after it; SPEEDL expires.
  const bool atRest = s.seq > st.issuedCycle + 1 && s.steady;
  if (st.motion == Motion::Ending) {  // STOP_PROGRAM: stopl(3.0) finished, the program's last statements
    if (!atRest) return true;
    const int o = m_params.registerOffset;
    m_robot.setOutputIntRegister(o + ur::kOutIntState, static_cast<std::int32_t>(ur::ControlState::Stopped));
    m_robot.setOutputIntRegister(o + ur::kOutIntAckSequence, st.ack);
    m_robot.setOutputIntRegister(o + ur::kOutIntDoneSequence, st.ack);
    m_messages.publishText(std::string(ur::kControlProgramName) + " stopped");
    m_robot.setProgramRunning(false);
    m_running = false;
    return false;
  }
  // Motion threads: a move (or the main loop's stopl) completes when the robot is at rest after it;
  // SPEEDL expires when its time limit passes without an update.
  if ((st.motion == Motion::Move || st.motion == Motion::Stopping) && atRest) {
    st.done = st.motion == Motion::Move ? st.moveSeq : st.stopSeq;
    st.motion = Motion::None;
  }
  if (st.motion == Motion::Speed && s.time - st.speedUpdatedAt >= st.speedT) {
    m_robot.stopL(st.speedA);
    st.motion = Motion::None;
  }
  if (st.motion == Motion::Stopping) return true;  // the main loop is blocked in stopl(): no reads, no writes

  const std::int32_t cmd = inInt(s, ur::kInIntCommand);
  const std::int32_t seq = inInt(s, ur::kInIntSequence);
  if (seq != st.ack) {
    st.ack = seq;
    if (cmd == static_cast<std::int32_t>(ur::ControlCommand::StopProgram)) {
      st.motion = Motion::Ending;
      st.issuedCycle = s.seq;
      m_robot.stopL(ur::kStopProgramDeceleration);
      return true;
    }
    if (!execute(cmd, seq, s, st)) return false;
    if (st.motion == Motion::Stopping) return true;  // published STATE=BUSY and ACK before stopl()
  }
  publish(st);
  return true;
}

bool ControlProgramExecutor::execute(std::int32_t cmd, std::int32_t seq, const RobotSnapshot& s, State& st) {
  using C = ur::ControlCommand;
  std::array<double, 6> v6{};
  for (int i = 0; i < 6; ++i) v6[static_cast<std::size_t>(i)] = in(s, i);
  const Pose pose = fromUrPose(UrPose{v6});
  switch (static_cast<C>(cmd)) {
    case C::Noop:
      st.done = seq;
      return true;
    case C::MoveJ:
    case C::MoveL: {
      const double v = in(s, 6), a = in(s, 7);
      if (!(v > 0 && a > 0)) break;
      st.moveJoint = cmd == static_cast<std::int32_t>(C::MoveJ);
      st.moveQ = v6;
      st.movePose = pose;
      st.moveV = v;
      st.moveA = a;
      st.moveSeq = seq;
      st.issuedCycle = s.seq;
      st.motion = Motion::Move;
      auto r = st.moveJoint ? m_robot.moveJ(st.moveQ, v, a) : m_robot.moveL(pose, v, a);
      if (!r) {
        fail(st.moveJoint ? "movej" : "movel", st.moveJoint ? "movej(move_q" : "movel(move_pose", r.error());
        return false;
      }
      return true;
    }
    case C::ServoL: {
      const double t = in(s, 8), lookahead = in(s, 9), gain = in(s, 10);
      if (!(t > 0 && lookahead >= ur::kServoLookaheadMin && lookahead <= ur::kServoLookaheadMax &&
            gain >= ur::kServoGainMin && gain <= ur::kServoGainMax)) {
        break;
      }
      st.servoPose = pose;
      st.servoT = t;
      st.servoLookahead = lookahead;
      st.servoGain = gain;
      st.motion = Motion::Servo;
      if (auto r = m_robot.servoL(pose, t, lookahead, gain); !r) {
        fail("servoj", "servoj(get_inverse_kin", r.error());
        return false;
      }
      st.done = seq;
      return true;
    }
    case C::SpeedL: {
      const double a = in(s, 7), limit = in(s, 8);
      if (!(a > 0 && limit > 0)) break;
      st.speedXd = v6;
      st.speedA = a;
      st.speedT = limit;
      st.speedUpdatedAt = s.time;
      st.motion = Motion::Speed;
      if (auto r = m_robot.speedL(st.speedXd, a, limit); !r) {
        fail("speedl", "speedl(xd", r.error());
        return false;
      }
      st.done = seq;
      return true;
    }
    case C::StopL: {
      const double dec = in(s, 7);
      if (!(dec > 0)) break;
      st.motion = Motion::Stopping;
      st.stopDeceleration = dec;
      st.stopSeq = seq;
      st.issuedCycle = s.seq;
      m_robot.setOutputIntRegister(m_params.registerOffset + ur::kOutIntState,
                                   static_cast<std::int32_t>(ur::ControlState::Busy));
      m_robot.setOutputIntRegister(m_params.registerOffset + ur::kOutIntAckSequence, seq);
      m_robot.stopL(dec);
      return true;
    }
    case C::SetToolDigitalOut:
    case C::SetStandardDigitalOut: {
      const bool tool = cmd == static_cast<std::int32_t>(C::SetToolDigitalOut);
      const std::int32_t n = inInt(s, ur::kInIntArg0), value = inInt(s, ur::kInIntArg1);
      if (n < 0 || n > (tool ? 1 : 7) || (value != 0 && value != 1)) break;
      if (tool) {
        m_robot.setToolDigitalOut(n, value == 1);
      } else {
        m_robot.setStandardDigitalOut(n, value == 1);
      }
      st.done = seq;
      return true;
    }
    default:
      break;
  }
  st.rejected = seq;
  return true;
}

void ControlProgramExecutor::resume(const RobotSnapshot& s, State& st) {
  // A paused URScript program continues where it was: an interrupted move, servo or stop goes on.
  st.issuedCycle = s.seq;
  switch (st.motion) {
    case Motion::Move:
      if (st.moveJoint) {
        (void)m_robot.moveJ(st.moveQ, st.moveV, st.moveA);
      } else {
        (void)m_robot.moveL(st.movePose, st.moveV, st.moveA);
      }
      break;
    case Motion::Servo:
      (void)m_robot.servoL(st.servoPose, st.servoT, st.servoLookahead, st.servoGain);
      break;
    case Motion::Stopping:
      m_robot.stopL(st.stopDeceleration);
      break;
    case Motion::Ending:
      m_robot.stopL(ur::kStopProgramDeceleration);
      break;
    case Motion::Speed:  // the SPEEDL time limit has run on during the pause: it expires at once if passed
    case Motion::None:
      break;
  }
}

void ControlProgramExecutor::publish(State& st) {
  ur::ControlState state = ur::ControlState::Ready;
  if (st.motion == Motion::Move) state = ur::ControlState::Busy;
  if (st.motion == Motion::Servo || st.motion == Motion::Speed) state = ur::ControlState::Streaming;
  st.heartbeat = st.heartbeat + 1 >= kHeartbeatWrap ? 0 : st.heartbeat + 1;
  const int o = m_params.registerOffset;
  m_robot.setOutputIntRegister(o + ur::kOutIntState, static_cast<std::int32_t>(state));
  m_robot.setOutputIntRegister(o + ur::kOutIntAckSequence, st.ack);
  m_robot.setOutputIntRegister(o + ur::kOutIntDoneSequence, st.done);
  m_robot.setOutputIntRegister(o + ur::kOutIntRejectedSequence, st.rejected);
  m_robot.setOutputIntRegister(o + ur::kOutIntHeartbeat, st.heartbeat);
  m_robot.setOutputIntRegister(o + ur::kOutIntProtocol, ur::kControlProtocolVersion);
}

}  // namespace skinlaser::sim
