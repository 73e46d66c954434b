#pragma once
// SimRobot's state (internal). Every public SimRobot call takes the mutex through run(), which also
// delivers the controller events the call produced to the sink after the mutex is released.
#include <algorithm>
#include <array>
#include <mutex>
#include <optional>
#include <type_traits>
#include <vector>

#include "devices/priority_inheritance_mutex.hpp"
#include "sim/sim_robot.hpp"
#include "sim_robot_motion.hpp"

namespace skinlaser::sim {

struct SimRobot::Impl {
  explicit Impl(const SimRobotParams& p);

  /// A move commanded while the robot was still moving: it starts once the brake has stopped the robot.
  struct PendingMove {
    bool joint = true;
    Joints q{};
    Pose pose = Pose::Identity();
    double speed = 0, accel = 0;
  };
  struct Watchdog {
    bool armed = false;
    std::string input;
    double period = 0, lastWrite = 0;
    /// Controller time until which no trip is judged: a period after the control loop last ran late, or
    /// after the reader of the inputs went unscheduled for half a period. The simulated controller shares
    /// its machine with the host; when the machine stalls it catches up its cycles in a burst, and its
    /// reader wakes, before the host (stalled too) has had a chance to write again.
    double graceUntil = 0;
    bool readerReporting = false;  ///< an RTDE session with input recipes reports its reads
    double readerPolled = 0;       ///< controller time of its last read
  };

  SimRobotParams params;
  detail::Arm arm;
  double dt = 0.002;

  /// The real-time threads (control loop, program, RTDE sessions) share it with the ordinary ones (camera,
  /// TOF, dashboard): it inherits priority.
  mutable devices::PriorityInheritanceMutex mutex;
  std::uint64_t seq = 0;
  std::array<RobotSnapshot, SimRobot::kRecentCycles> recent;  ///< end-of-cycle snapshots, by seq % size
  Joints q{}, qd{}, qdd{};
  Twist twist{};  ///< TCP twist over the last cycle (pose difference / dt), like qd for the joints
  RobotMode robotMode = RobotMode::PowerOff;
  SafetyMode safetyMode = SafetyMode::Normal;
  RuntimeState runtimeState = RuntimeState::Stopped;
  bool programRunning = false;
  double modeReadyAt = 0;  ///< when POWER_ON becomes IDLE, or IDLE (brakes releasing) becomes RUNNING
  bool brakeReleaseRequested = false;
  double protectiveStopAt = 0;
  double slider = 1.0, scaling = 1.0;
  std::unique_ptr<detail::Motion> motion;
  bool braking = false;  ///< motion is a joint-space brake (the last resort, never checked)
  std::optional<PendingMove> pending;
  Watchdog watchdog;
  IoState io;
  std::array<double, 6> tcpOffset{};
  std::function<void(const ControllerEvent&)> sink;
  std::vector<ControllerEvent> events;

  double now() const { return static_cast<double>(seq) / params.controlRate; }
  /// Deceleration of controlled stops (protective stop, program stop): the smallest joint acceleration limit.
  double hardDecel() const { return *std::min_element(arm.limits.acceleration.begin(), arm.limits.acceleration.end()); }
  bool atRest() const;
  bool steady() const;
  /// Empty when motion commands may run; otherwise why not ("robot mode is IDLE ...").
  std::string motionBlocker() const;
  void emit(ControllerEvent::Kind kind, std::string text);
  void enterProtectiveStop(const std::string& reason);
  void stopProgram(RuntimeState state);
  /// Replaces the motion with a joint-space brake (or nothing when the robot is at rest).
  void brake(double decel);
  void setMotion(std::unique_ptr<detail::Motion> m, bool isBrake = false);
  Expected<void> startMove(const PendingMove& move);
  Expected<void> commandMove(const PendingMove& move);
  Twist tcpTwist() const { return twist; }

  // One control cycle (sim_robot_control.cpp).
  void step(bool catchingUp);
  void updateModes(double t);
  void integrate(double t, double scalingRate);
  std::optional<std::string> checkLimits(const Joints& next, const Joints& qdNext, const Joints& qddNext,
                                         double scalingRate) const;
  RobotSnapshot snapshot() const;

  /// Runs f under the mutex, then hands the events it raised to the sink outside the lock.
  template <class F>
  auto run(F&& f) -> decltype(f()) {
    std::vector<ControllerEvent> raised;
    std::function<void(const ControllerEvent&)> target;
    auto deliver = [&] {
      if (target) {
        for (const ControllerEvent& e : raised) target(e);
      }
    };
    if constexpr (std::is_void_v<decltype(f())>) {
      {
        std::lock_guard lock(mutex);
        f();
        raised.swap(events);
        target = sink;
      }
      deliver();
    } else {
      std::optional<decltype(f())> result;
      {
        std::lock_guard lock(mutex);
        result.emplace(f());
        raised.swap(events);
        target = sink;
      }
      deliver();
      return std::move(*result);
    }
  }
};

}  // namespace skinlaser::sim
