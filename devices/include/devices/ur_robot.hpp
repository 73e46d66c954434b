#pragma once
// The UR5 driver the worker layer uses: one object per controller. It combines
//  - the dashboard server (29999): power on, brake release, protective-stop unlock, program state;
//  - the primary interface (30001): upload of the project's control program (ur_control_script.hpp)
//    and the robot messages that come back (runtime exceptions name the failing line, protective stops
//    their cause); the secondary interface (30002) takes scripts too but sends no robot messages;
//  - RTDE (30004): the robot state at the controller's rate, and every command through the control
//    program's registers (docs/ur_control_protocol.md).
// Shaped after ur_rtde's control and receive interfaces: blocking or asynchronous moveJ/moveL, servoL and
// speedL streaming, stopL. A keepalive thread re-sends the command recipe at keepaliveFrequency from
// before the upload until stopControl(), which feeds the program's RTDE watchdog while this host lives;
// when the host dies or the link drops, the writes stop and the controller stops the robot.
//
// State: every reading carries the RTDE package number, the controller timestamp and the local receive
// time, and is marked stale (with the reason) when the link is down, the stream stalled or the newest
// package is older than maxStateAge. Commands refuse to run on stale state.
//
// Threads: the command calls are serialised internally and may come from any thread; a discrete command
// (move, stop, digital output) waits until the program has taken it before the next command can replace
// it in the registers, so a tool output set from the laser thread is never lost under a servoL stream.
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/priority_inheritance_mutex.hpp"
#include "devices/robot_io.hpp"
#include "devices/rtde_client.hpp"
#include "devices/ur_control_script.hpp"
#include "devices/ur_dashboard_client.hpp"
#include "devices/ur_primary_client.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser::devices {

using ur::RuntimeState;

struct UrRobotParams {
  std::string host = "127.0.0.1";
  RobotPorts ports;
  double rtdeFrequency = 0;           ///< Hz of the state stream; 0 = the controller's maximum (125 or 500)
  ur::ControlScriptParams script;     ///< watchdog frequency and register offset of the control program
  double keepaliveFrequency = 100.0;  ///< Hz; must exceed script.watchdogMinFrequency
  std::chrono::milliseconds connectTimeout{3000};
  std::chrono::milliseconds commandTimeout{1000};  ///< until the program has taken a command
  std::chrono::milliseconds startTimeout{5000};    ///< upload until the program reports READY
  std::chrono::milliseconds maxStateAge{20};       ///< older state is stale (SafetyConfig::maxRobotStateAge)
  std::size_t historyCapacity = 8192;              ///< states kept for takeHistory() (16 s at 500 Hz)
  /// SCHED_FIFO priority of the keepalive and the RTDE reader threads (ur_rtde runs its threads so too);
  /// 0 = normal scheduling. Refused (no CAP_SYS_NICE) they run normally and scheduling() says why.
  int realtimePriority = 80;
};

/// The driver parameters for the robot of a cell configuration, with every port shifted by portOffset.
UrRobotParams urRobotParams(const CellConfig& config, int portOffset = 0);

/// The robot mode, safety mode and program state of an RTDE package whose output recipe holds
/// robot_mode, safety_mode and runtime_state (kModeOutputs); a missing one reads as DISCONNECTED, NORMAL
/// and STOPPED.
struct UrModes {
  ur::RobotMode robot = ur::RobotMode::Disconnected;
  ur::SafetyMode safety = ur::SafetyMode::Normal;
  ur::RuntimeState runtime = ur::RuntimeState::Stopped;
};
inline constexpr std::array<const char*, 3> kModeOutputs = {"robot_mode", "safety_mode", "runtime_state"};
UrModes modesOf(const RtdeState& s);

/// One state sample of the robot, from one RTDE package.
struct UrRobotState {
  std::uint64_t seq = 0;      ///< RTDE package number (local, +1 per package)
  double controllerTime = 0;  ///< s, controller clock
  std::chrono::steady_clock::time_point receivedAt;
  bool stale = true;
  std::string staleReason;

  Pose T_B_E = Pose::Identity();         ///< actual TCP pose (the controller's TCP is the flange E)
  Pose target_T_B_E = Pose::Identity();  ///< commanded TCP pose
  std::array<double, 6> q{}, qd{};       ///< actual joint positions (rad) and speeds (rad/s)
  std::array<double, 6> tcpSpeed{};      ///< m/s, rad/s in B
  ur::RobotMode robotMode = ur::RobotMode::Disconnected;
  ur::SafetyMode safetyMode = ur::SafetyMode::Normal;
  std::uint32_t safetyStatusBits = 0;
  std::uint32_t robotStatusBits = 0;
  RuntimeState runtimeState = RuntimeState::Stopped;
  double speedScaling = 0;  ///< the controller's actual scaling, 0..1
  std::uint64_t digitalInputs = 0, digitalOutputs = 0;
  std::array<double, 2> analogInputs{};  ///< standard analog inputs, V

  // The control program's output registers.
  ur::ControlState controlState = ur::ControlState::Stopped;
  std::int32_t ackSequence = 0, doneSequence = 0, rejectedSequence = 0, heartbeat = 0, protocol = 0;

  bool controlProgramRunning() const {
    return runtimeState == RuntimeState::Playing && protocol == ur::kControlProtocolVersion;
  }
  bool protectiveStop() const { return safetyMode == ur::SafetyMode::ProtectiveStop; }
};

class UrRobot : public RobotIo {
 public:
  /// Connects to the dashboard, the primary interface and RTDE, sets up the recipes and starts the
  /// state stream. It moves nothing and uploads nothing.
  static Expected<std::unique_ptr<UrRobot>> connect(const UrRobotParams& params);
  /// Ends the control program if this object started it (STOP_PROGRAM, then dashboard stop), then
  /// stops the keepalive and closes every connection.
  ~UrRobot() override;
  UrRobot(const UrRobot&) = delete;
  UrRobot& operator=(const UrRobot&) = delete;

  const UrRobotParams& params() const { return m_params; }
  rtde::ControllerVersion controllerVersion() const;
  double stateFrequency() const;  ///< Hz of the RTDE state stream

  // --- state (any thread) ---
  UrRobotState state() const;
  /// Waits for a state newer than afterSeq.
  Expected<UrRobotState> waitForState(std::uint64_t afterSeq, std::chrono::milliseconds timeout) const;
  /// Every state since the last call, oldest first (bounded; for logging and path-error scoring).
  std::vector<UrRobotState> takeHistory();
  RtdeHealth rtdeHealth() const;
  /// How the threads that feed the watchdog and read the state are scheduled, e.g.
  /// "keepalive SCHED_FIFO 80, state reader SCHED_FIFO 80".
  std::string scheduling() const;
  /// Runtime exceptions and other robot messages from the primary interface since the last call.
  std::vector<ur::ReceivedMessage> takeMessages();

  // --- power and program (blocking) ---
  /// Power on and brake release through the dashboard, until robot mode RUNNING in the dashboard and in the
  /// RTDE state (which follows a few packages later); only the wait when it is running already.
  Expected<void> powerOn(std::chrono::milliseconds timeout = std::chrono::seconds(30));
  Expected<void> unlockProtectiveStop();
  /// Starts the keepalive, uploads the control program and waits until it reports READY with a beating
  /// heart. A runtime exception the controller reports for it is returned as the error.
  Expected<void> startControl();
  /// STOP_PROGRAM: the robot stops, the program ends. Then the keepalive stops.
  Expected<void> stopControl();
  bool controlRunning() const;
  /// After a dropped RTDE link: connects again (recipes restored) and waits for state. The controller's
  /// watchdog has stopped the program meanwhile, so control must be started again; nothing resumes by itself.
  Expected<void> reconnect();

  // --- motion; poses are T_B_E in metres / axis-angle ---
  /// Blocking unless async; an asynchronous move returns once the program has taken it, then
  /// waitForMotion() or state().doneSequence tells when it ended.
  Expected<void> moveJ(const std::array<double, 6>& q, double speed, double acceleration, bool async = false);
  Expected<void> moveL(const Pose& T_B_E, double speed, double acceleration, bool async = false);
  /// Waits until the last asynchronous move is done (or fails on a protective stop, a stopped program,
  /// stale state or the timeout).
  Expected<void> waitForMotion(std::chrono::milliseconds timeout);
  /// One streaming update: the TCP tracks T_B_E (servoj semantics; call once per `time`). Not blocking.
  Expected<void> servoL(const Pose& T_B_E, double time, double lookahead = 0.1, double gain = 300);
  /// One streaming twist update; the program stops by itself when `time` passes without a new one.
  Expected<void> speedL(const std::array<double, 6>& twist, double acceleration, double time);
  /// Decelerates to rest (blocking until the robot stands still).
  Expected<void> stopL(double deceleration = 2.0);

  // --- I/O (RobotIo) ---
  Expected<void> setToolDigitalOut(int n, bool value) override;
  Expected<void> setStandardDigitalOut(int n, bool value);
  Expected<DigitalInputs> digitalInputs() const override;
  Expected<AnalogInput> analogInput(int n) const override;

 private:
  struct Command {
    ur::ControlCommand id = ur::ControlCommand::Noop;
    std::array<double, ur::kInDoubleCount> d{};
    std::int32_t i0 = 0, i1 = 0;
  };
  enum class Wait { Ack, Done };

  UrRobot(UrRobotParams params, std::unique_ptr<ur::DashboardClient> dashboard,
          std::unique_ptr<ur::PrimaryClient> primary, std::unique_ptr<RtdeClient> rtde);
  Expected<void> setupRtde();
  UrRobotState toState(const RtdeState& s, const RtdeReading* reading) const;
  /// Writes the command with a new sequence number; returns that number.
  Expected<std::int32_t> issue(const Command& command);
  Expected<void> waitFor(std::int32_t seq, Wait wait, std::chrono::milliseconds timeout, const char* what);
  Expected<void> sendLocked();
  /// The controller's own words for a protective stop or a stopped program since the latest command (its error-code
  /// message on the primary interface), e.g. "movel: joint 4 speed ... above the limit"; empty if none came.
  std::string controllerReason();
  Expected<void> requireReady(const char* what);
  Expected<void> setDigitalOut(ur::ControlCommand id, int n, bool value, const char* what);
  void keepaliveLoop();
  void startKeepalive();
  void stopKeepalive();

  UrRobotParams m_params;
  std::unique_ptr<ur::DashboardClient> m_dashboard;
  std::unique_ptr<ur::PrimaryClient> m_primary;
  std::unique_ptr<RtdeClient> m_rtde;
  std::shared_ptr<const RtdeOutputRecipe> m_outputs;
  std::uint8_t m_inputRecipe = 0;

  std::mutex m_commandMutex;  ///< serialises commands (held while a discrete command waits for its ack)
  /// Guards m_current and the RTDE send of the input package (the keepalive, a real-time thread, takes it too).
  PriorityInheritanceMutex m_writeMutex;
  Command m_current;
  std::int32_t m_sequence = 0;                       ///< sequence number in the registers now
  std::int32_t m_lastAsync = 0;                      ///< the last asynchronous move's sequence number
  std::chrono::steady_clock::time_point m_issuedAt;  ///< when the latest command was written (m_writeMutex)
  std::atomic<bool> m_controlStarted{false};

  mutable std::mutex m_keepaliveMutex;
  std::condition_variable m_keepaliveWake;
  bool m_keepaliveStop = false;
  std::string m_keepaliveScheduling = "not started";
  std::thread m_keepalive;
};

}  // namespace skinlaser::devices
