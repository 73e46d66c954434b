// SimRobot: the control cycle (modes, watchdog, slider ramp, motion integration under the joint limits)
// and the snapshot it publishes.
#include <algorithm>
#include <cmath>

#include "pipeline/text_format.hpp"
#include "pipeline/ur_pose.hpp"
#include "sim_robot_impl.hpp"

namespace skinlaser::sim {
namespace {

constexpr double kSliderRampRate = 1.0;  // 1/s: a slider change during motion is ramped, 1 -> 0.5 takes 0.5 s

}  // namespace

void SimRobot::Impl::updateModes(double t) {
  if (robotMode == RobotMode::PowerOn && t >= modeReadyAt - 1e-12) {
    robotMode = RobotMode::Idle;
    if (brakeReleaseRequested) modeReadyAt = t + params.brakeReleaseDuration;
  } else if (robotMode == RobotMode::Idle && brakeReleaseRequested && t >= modeReadyAt - 1e-12) {
    robotMode = RobotMode::Running;
    brakeReleaseRequested = false;
  }
}

void SimRobot::Impl::step(bool catchingUp) {
  const double t0 = now();
  const double t1 = static_cast<double>(seq + 1) / params.controlRate;
  updateModes(t1);
  if (catchingUp) watchdog.graceUntil = t1 + watchdog.period;
  const bool readerSawSilence =
      !watchdog.readerReporting || watchdog.readerPolled - watchdog.lastWrite > watchdog.period + 1e-9;
  if (watchdog.armed && programRunning && t1 > watchdog.graceUntil && readerSawSilence &&
      t1 - watchdog.lastWrite > watchdog.period + 1e-9) {
    emit(ControllerEvent::Kind::Error,
         formatText("RTDE input watchdog: %s not written for %.3f s (minimum frequency %.3g Hz); program stopped",
                    watchdog.input.c_str(), t1 - watchdog.lastWrite, 1.0 / watchdog.period));
    stopProgram(RuntimeState::Stopped);
  }
  if (motion && !motion->isStop() && !motionBlocker().empty()) brake(hardDecel());

  const double before = scaling;
  if (steady()) {
    scaling = slider;
  } else {
    scaling += std::clamp(slider - scaling, -kSliderRampRate * dt, kSliderRampRate * dt);
  }
  integrate(t0, steady() ? 0.0 : (scaling - before) / dt);
  ++seq;
}

std::optional<std::string> SimRobot::Impl::checkLimits(const Joints& next, const Joints& qdNext, const Joints& qddNext,
                                                       double scalingRate) const {
  const JointLimits& l = arm.limits;
  const double speedScale = motion && motion->isStop() ? 1.0 : scaling;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(next[i])) return formatText("joint %d position is not finite", i + 1);
    if (next[i] < l.positionMin[i] - 1e-9 || next[i] > l.positionMax[i] + 1e-9) {
      return formatText("joint %d position %.4f rad outside [%.4f, %.4f] rad", i + 1, next[i], l.positionMin[i],
                        l.positionMax[i]);
    }
    const double vLimit = l.speed[i] * speedScale * (1 + 1e-9) + 1e-9;
    if (std::abs(qdNext[i]) > vLimit) {
      return formatText("joint %d speed %.4f rad/s above the limit %.4f rad/s", i + 1, std::abs(qdNext[i]), vLimit);
    }
    const double aLimit = l.acceleration[i] * (1 + 1e-6) + std::abs(scalingRate) * l.speed[i] + 1e-6;
    if (std::abs(qddNext[i]) > aLimit) {
      return formatText("joint %d acceleration %.3f rad/s^2 above the limit %.3f rad/s^2", i + 1, std::abs(qddNext[i]),
                        aLimit);
    }
  }
  return std::nullopt;
}

void SimRobot::Impl::integrate(double t0, double scalingRate) {
  const detail::MotionInput in{arm, q, qd, dt, scaling, t0};
  auto propose = [&] {
    if (!motion) return detail::MotionOutput{detail::MotionOutput::Status::Done, q, {}};
    return motion->step(in);
  };
  auto rates = [&](const Joints& next, Joints& v, Joints& a) {
    for (int i = 0; i < 6; ++i) {
      v[i] = (next[i] - q[i]) / dt;
      a[i] = (v[i] - qd[i]) / dt;
    }
  };
  detail::MotionOutput out = propose();
  Joints v{}, a{};
  if (out.status == detail::MotionOutput::Status::Fault) {
    if (motion->isStop()) {
      setMotion(detail::makeJointBrake(hardDecel()), true);  // a stop always stops
    } else {
      enterProtectiveStop(out.fault);
    }
    out = propose();
  } else if (motion && !braking) {
    rates(out.q, v, a);
    if (const auto violation = checkLimits(out.q, v, a, scalingRate)) {
      if (motion->isStop()) {
        setMotion(detail::makeJointBrake(hardDecel()), true);  // a stop always stops
      } else {
        enterProtectiveStop(*violation);
      }
      out = propose();
    }
  }
  rates(out.q, v, a);
  const Pose before = arm.tcp(q), after = arm.tcp(out.q);
  const Eigen::Vector3d dp = (after.translation() - before.translation()) / dt;
  const Eigen::Vector3d dr = rotationVectorFromMatrix(after.linear() * before.linear().transpose()) / dt;
  twist = {dp.x(), dp.y(), dp.z(), dr.x(), dr.y(), dr.z()};
  q = out.q;
  qd = v;
  qdd = a;
  if (out.status == detail::MotionOutput::Status::Done) {
    motion.reset();
    braking = false;
    if (pending && atRest()) {
      const PendingMove move = *pending;
      pending.reset();
      (void)startMove(move);  // a failure is a protective stop with its event
    }
  }
}

RobotSnapshot SimRobot::Impl::snapshot() const {
  RobotSnapshot s;
  s.seq = seq;
  s.time = now();
  s.q = s.qTarget = q;
  s.qd = s.qdTarget = qd;
  s.qddTarget = qdd;
  s.tcp = s.targetTcp = arm.tcp(q);
  s.tcpSpeed = s.targetTcpSpeed = tcpTwist();
  s.tcpOffset = tcpOffset;
  s.robotMode = robotMode;
  s.safetyMode = safetyMode;
  s.runtimeState = runtimeState;
  const bool powered =
      robotMode == RobotMode::PowerOn || robotMode == RobotMode::Idle || robotMode == RobotMode::Running;
  s.robotStatusBits = (powered ? 1u : 0u) | (programRunning ? 2u : 0u);
  switch (safetyMode) {
    case SafetyMode::Normal:
      s.safetyStatusBits = 1u << 0;
      break;
    case SafetyMode::Reduced:
      s.safetyStatusBits = 1u << 1;
      break;
    case SafetyMode::ProtectiveStop:
      s.safetyStatusBits = (1u << 2) | (1u << 10);  // protective stop, stopped due to safety
      break;
    default:
      s.safetyStatusBits = 1u << 10;
      break;
  }
  s.speedScaling = scaling;
  s.targetSpeedFraction = slider;
  s.programRunning = programRunning;
  s.steady = steady();
  s.io = io;
  return s;
}

}  // namespace skinlaser::sim
