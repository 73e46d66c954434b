#pragma once
// Motion generators of the simulated UR5 (internal to SimRobot). Each active motion proposes the joint
// positions at the end of the next control cycle; SimRobot checks them against the joint limits and turns
// a failed proposal (IK failure, limit) into a protective stop. Motions hold no locks and no threads.
#include <memory>
#include <string>

#include "pipeline/linear_move.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "sim/sim_robot.hpp"

namespace skinlaser::sim::detail {

/// The arm the motions drive: kinematics, joint limits and the TCP in the flange frame.
struct Arm {
  DhParams dh = DhParams::ur5();
  JointLimits limits;
  Pose T_E_T = Pose::Identity();  ///< TCP in the flange frame (set_tcp)

  Pose tcp(const Joints& q) const { return forwardKinematics(q, dh) * T_E_T; }
  /// Geometric Jacobian at the TCP point, base frame: [v; w] = J qd.
  Eigen::Matrix<double, 6, 6> tcpJacobian(const Joints& q) const;
  /// Inverse kinematics of a TCP pose, nearest `seed`; nullopt when unreachable.
  std::optional<Joints> ik(const Pose& T_B_T, const Joints& seed) const;
};

/// IK of the next pose of a path, seeded with the current joints `q`. A joint that would have to leave its
/// [-2pi, 2pi] range shows up as a 2*pi jump of the wrapped solution and is reported as a position limit.
/// On failure `fault` says why ("<what>: ..."); progress in [0, 1] is quoted, a negative one is not.
std::optional<Joints> followPose(const Arm& arm, const Pose& pose, const Joints& q, const char* what, double progress,
                                 std::string& fault);

/// Rest-to-rest trapezoidal (or triangular) velocity profile over a scalar distance.
struct Trapezoid {
  double distance = 0, speed = 0, accel = 0;  ///< peak speed actually reached is vPeak
  double vPeak = 0, tAccel = 0, duration = 0;
  static Trapezoid plan(double distance, double speed, double accel);
  double position(double t) const;  ///< clamped to [0, distance]
};

struct MotionInput {
  const Arm& arm;
  Joints q, qd;        ///< state at the start of the cycle
  double dt = 0;       ///< control period, s
  double scaling = 1;  ///< effective speed scaling (the slider, ramped)
  double time = 0;     ///< controller time at the start of the cycle, s
};

struct MotionOutput {
  enum class Status { Moving, Done, Fault } status = Status::Moving;
  Joints q{};         ///< joint positions at the end of the cycle (Moving, Done)
  std::string fault;  ///< why the motion cannot continue (Fault)
};

class Motion {
 public:
  virtual ~Motion() = default;
  virtual MotionOutput step(const MotionInput& in) = 0;
  /// A stop never faults: if its proposal breaks a limit, SimRobot brakes in joint space instead.
  virtual bool isStop() const { return false; }
  /// At its target and waiting for more input (a servo holding its last target): the robot may be steady.
  virtual bool holding() const { return false; }
};

/// movej: straight line in joint space, leading axis at (speed, accel), time-scaled by the slider.
std::unique_ptr<Motion> makeJointMove(const Joints& from, const Joints& to, double speed, double accel);
/// movel: straight TCP line with orientation slerp; path length max(|dp|, kMoveLRotationRadius * angle).
std::unique_ptr<Motion> makeLinearMove(const Pose& from, const Pose& to, double speed, double accel);
/// stopj / controlled stop: every joint decelerates proportionally so that the leading one does at `decel`.
std::unique_ptr<Motion> makeJointBrake(double decel);

/// servoj/servol: a critically damped second-order tracker of a reference that ramps linearly from where
/// it was to each new target over the command's `time` (UR: "time the command controls the robot"), then
/// holds it (no extrapolation). Natural frequency w = min(sqrt(gain), 2 / lookahead, 0.3 / dt); the
/// reference velocity is fed forward, so a constant-velocity target is followed without lag in steady
/// state. Output saturates at the slider-scaled joint speed and the joint acceleration limit.
class ServoMotion : public Motion {
 public:
  ServoMotion(const Joints& q, const Joints& qd);
  /// New target joints; fails when following it would need more than the joint speed limit.
  Expected<void> setTarget(const Joints& target, double time, double lookahead, double gain, double now, const Arm& arm,
                           double dt);
  const Joints& lastTarget() const { return m_end; }
  MotionOutput step(const MotionInput& in) override;
  bool holding() const override { return m_holding; }

 private:
  Joints reference(double t, Joints* velocity) const;
  Joints m_start{}, m_end{}, m_velocity{};
  double m_t0 = 0, m_rampTime = 0, m_omega = 20;
  bool m_holding = false;
};

/// speedl/stopl: the TCP twist ramps to the target at `accel` (m/s^2 and rad/s^2), the pose is integrated
/// exactly in Cartesian space and followed through IK. With time > 0 it decelerates after `time`.
class SpeedMotion : public Motion {
 public:
  SpeedMotion(const Pose& start, const Twist& current, bool stop);
  void setTarget(const Twist& xd, double accel, double time, double now);
  MotionOutput step(const MotionInput& in) override;
  bool isStop() const override { return m_stop; }

 private:
  Pose m_pose;
  Eigen::Matrix<double, 6, 1> m_v, m_target;
  double m_accel = 1, m_endTime = -1;
  bool m_stop = false;
};

}  // namespace skinlaser::sim::detail
