#pragma once
// The simulated UR5 controller's robot: joint state integrated at the control rate (500 Hz e-Series,
// 125 Hz CB3), robot/safety/runtime modes, I/O and the RTDE register bank, and the motion commands a
// URScript program issues (movel, movej, servol, speedl, stopl). Thread-safe: the cell's control thread
// calls step(); servers and the program executor call the rest from their own threads.
#include <array>
#include <bitset>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "devices/ur_primary_protocol.hpp"
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser::sim {

using Joints = std::array<double, 6>;
using Twist = std::array<double, 6>;  ///< [vx vy vz wx wy wz] in the base frame, m/s and rad/s

// UR's robot, safety and runtime modes, with UR's numbers (the drivers' own enumerations).
using devices::ur::RobotMode;
using devices::ur::RuntimeState;
using devices::ur::SafetyMode;

/// Controller I/O and the general-purpose registers RTDE exposes (indices as UR numbers them).
struct IoState {
  std::array<std::int32_t, 48> inputIntRegister{};
  std::array<double, 48> inputDoubleRegister{};
  std::bitset<64> inputBitRegister;  ///< input_bit_register_64 .. _127
  std::array<std::int32_t, 48> outputIntRegister{};
  std::array<double, 48> outputDoubleRegister{};
  std::bitset<64> outputBitRegister;  ///< output_bit_register_64 .. _127
  std::uint64_t digitalOutputs = 0;   ///< actual_digital_output_bits: standard 0-7, configurable 8-15, tool 16-17
  std::uint64_t digitalInputs = 0;    ///< actual_digital_input_bits: standard 0-7, configurable 8-15, tool 16-17
  std::array<double, 2> standardAnalogInput{};  ///< volts (e.g. a laser energy monitor)
  std::array<double, 2> standardAnalogOutput{};
};

struct RobotSnapshot {
  std::uint64_t seq = 0;  ///< control cycles since boot
  double time = 0;        ///< controller time since boot, s (RTDE "timestamp")
  Joints q{}, qd{};       ///< actual joint positions (rad) and speeds (rad/s)
  Joints qTarget{}, qdTarget{}, qddTarget{};
  Pose tcp = Pose::Identity();  ///< actual TCP pose T_B_E (tool flange plus tcpOffset)
  Pose targetTcp = Pose::Identity();
  Twist tcpSpeed{}, targetTcpSpeed{};
  std::array<double, 6> tcpOffset{};  ///< UR pose vector of the TCP in the flange frame
  RobotMode robotMode = RobotMode::PowerOff;
  SafetyMode safetyMode = SafetyMode::Normal;
  RuntimeState runtimeState = RuntimeState::Stopped;
  std::uint32_t robotStatusBits = 0;   ///< bit 0 power on, 1 program running, 2 teach button, 3 power button
  std::uint32_t safetyStatusBits = 1;  ///< bit 0 normal, 2 protective stop, ... (UR's layout)
  double speedScaling = 1.0;
  double targetSpeedFraction = 1.0;
  bool programRunning = false;
  bool steady = true;  ///< no motion in progress and joints at rest
  IoState io;
};

struct SimRobotParams {
  double controlRate = 500.0;  ///< Hz; 125 for CB3
  Joints home = {0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0};
  bool startPoweredOn = false;  ///< false: POWER_OFF until "power on" and "brake release"
  DhParams dh = DhParams::ur5();
  JointLimits limits;                 ///< position, speed and acceleration limits of every joint
  double powerOnDuration = 0.5;       ///< s in POWER_ON before IDLE
  double brakeReleaseDuration = 0.5;  ///< s from "brake release" (in IDLE) to RUNNING
  double protectiveStopHold = 5.0;    ///< s before a protective stop can be unlocked (UR: 5 s)
  /// SCHED_FIFO priority of the controller's real-time threads: the control loop, the control program and
  /// the RTDE sessions (a UR controller runs them on a real-time kernel); 0 = normal scheduling.
  int realtimePriority = 0;
};

/// Events the controller reports on its primary stream (runtime exceptions, protective stops...).
struct ControllerEvent {
  enum class Kind { Info, Warning, Error, ProtectiveStop, RuntimeException } kind = Kind::Info;
  std::string text;
};

class SimRobot {
 public:
  explicit SimRobot(const SimRobotParams& params = {});
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  double controlPeriod() const;
  /// Called first by each of the controller's real-time threads: puts the calling thread under SCHED_FIFO
  /// at SimRobotParams::realtimePriority and says what it runs under (devices::enterRealtime).
  std::string enterRealtime() const;
  /// Advances one control cycle: integrates the active motion within joint position, speed and
  /// acceleration limits (scaled by the speed slider), runs the watchdog, updates the snapshot.
  /// `catchingUp` marks a cycle the cell's loop runs late, back to back after its own stall: the RTDE
  /// watchdog is not judged on such cycles (the input threads stalled with the loop; a real controller
  /// never runs late, so only the host's silence may trip it), it is judged again on the next on-time cycle.
  void step(bool catchingUp = false);
  RobotSnapshot snapshot() const;
  /// Cycles whose end-of-cycle snapshots are kept for snapshotOfCycle().
  static constexpr std::size_t kRecentCycles = 128;
  /// The snapshot taken at the end of control cycle `seq`, if it is among the last kRecentCycles (an output
  /// stream that fell behind catches up from these instead of skipping cycles).
  std::optional<RobotSnapshot> snapshotOfCycle(std::uint64_t seq) const;

  // Power and safety (dashboard and primary-interface commands).
  Expected<void> powerOn();
  Expected<void> powerOff();
  Expected<void> brakeRelease();
  Expected<void> unlockProtectiveStop();
  void protectiveStop(const std::string& reason);
  void setSpeedSlider(double fraction);

  // Program lifecycle (a primary program uploaded over 30001/30002, or the dashboard's play/stop).
  /// Starting is refused (an Error event, the program stays stopped) unless RUNNING with safety NORMAL or
  /// REDUCED. Stopping brakes the robot, drops the motion and removes the watchdog.
  void setProgramRunning(bool running);

  /// set_tcp: the TCP as a UR pose vector in the flange frame. Refused while the robot moves.
  Expected<void> setTcpOffset(const std::array<double, 6>& tcpOffset);

  // Motion commands, TCP poses in the base frame. A new command replaces the active one.
  // They return at once; step() runs them. Accepted only while RUNNING, safety NORMAL/REDUCED and a program
  // runs (else InvalidArgument, nothing changes). moveJ/moveL commanded while the robot moves first brake it
  // in joint space, then start from rest. An unreachable target, an IK failure on the way or a joint
  // position/speed/acceleration limit is a protective stop (Unreachable error, ProtectiveStop event): the
  // robot brakes at the joint acceleration limit, the program pauses, the motion is dropped for good.
  // Speeds are time-scaled by the slider (ramped at 1/s while moving). Actual = target joints (ideal servo).
  Expected<void> moveJ(const Joints& q, double speed, double acceleration);
  Expected<void> moveL(const Pose& target, double speed, double acceleration);
  /// Streaming Cartesian servo: the TCP tracks the latest target (lookahead/gain as UR's servoj). Model: the
  /// reference ramps to each target's IK over `time`, then holds (no extrapolation); a critically damped
  /// tracker with w = min(sqrt(gain), 2 / lookahead, 0.3 / dt) and velocity feed-forward follows it.
  Expected<void> servoL(const Pose& target, double time, double lookahead, double gain);
  Expected<void> speedL(const Twist& xd, double acceleration, double time);
  void stopL(double deceleration);
  void stopJ(double deceleration);

  // RTDE watchdog: if the named input register is not written for longer than 1 / minFrequency the
  // program is stopped and the robot stops ("stop" action); called by the program executor.
  void setWatchdog(const std::string& inputName, double minFrequency);
  /// Called by the RTDE server whenever a client writes an input (name as in the RTDE guide).
  void noteInputWritten(const std::string& inputName);
  /// Called by the RTDE server's session that holds input recipes each time it has read its socket
  /// (`connected`), and once when it ends (not connected). While one reports, the watchdog trips only when
  /// that reader ran a whole period after the last write and saw none: a reader the machine did not
  /// schedule cannot have seen the host's writes, and the host is not blamed for it.
  void noteInputsPolled(bool connected);

  // I/O and registers.
  void setToolDigitalOut(int n, bool value);
  void setStandardDigitalOut(int n, bool value);
  void setDigitalInput(int bit, bool value);  ///< wiring from devices (e.g. laser emission feedback)
  void setStandardAnalogInput(int n, double volts);
  void setInputIntRegister(int i, std::int32_t v);
  void setInputDoubleRegister(int i, double v);
  void setInputBitRegister(int i, bool v);  ///< i in 64..127
  void setOutputIntRegister(int i, std::int32_t v);
  void setOutputDoubleRegister(int i, double v);
  void setOutputBitRegister(int i, bool v);
  std::int32_t inputIntRegister(int i) const;
  double inputDoubleRegister(int i) const;

  /// Receives controller events (for the primary stream); set before the cell starts.
  void setEventSink(std::function<void(const ControllerEvent&)> sink);

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::sim
