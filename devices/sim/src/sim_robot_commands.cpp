// SimRobot: the motion commands of a URScript program (movej, movel, servol, speedl, stopl, stopj).
// Bad arguments are refused with InvalidArgument and change nothing; a target the arm cannot reach or a
// joint limit it would cross is a protective stop (and an Unreachable error).
#include <algorithm>
#include <cmath>

#include "pipeline/text_format.hpp"
#include "sim_robot_impl.hpp"

namespace skinlaser::sim {
namespace {

constexpr double kLookaheadMin = 0.03, kLookaheadMax = 0.2;  // URScript servoj ranges
constexpr double kGainMin = 100, kGainMax = 2000;

bool finite(const Pose& T) {
  return T.matrix().allFinite();
}
bool rotationValid(const Pose& T) {
  return finite(T) && (T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         T.linear().determinant() > 0;
}
template <class A>
bool finite(const A& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

Expected<void> SimRobot::Impl::startMove(const PendingMove& move) {
  if (move.joint) {
    setMotion(detail::makeJointMove(q, move.q, move.speed, move.accel));
    return {};
  }
  if (!arm.ik(move.pose, q)) {
    const Pose flange = move.pose * arm.T_E_T.inverse();
    const auto why = checkReachable(flange, q, arm.limits, SingularityMargins{0, 0, 0}, arm.dh);
    const std::string reason =
        "movel: target unreachable: " + (why ? std::string("no IK solution") : why.error().message);
    enterProtectiveStop(reason);
    return makeError(ErrorCode::Unreachable, reason);
  }
  setMotion(detail::makeLinearMove(arm.tcp(q), move.pose, move.speed, move.accel));
  return {};
}

Expected<void> SimRobot::Impl::commandMove(const PendingMove& move) {
  if (atRest()) return startMove(move);
  // Moving (a servo, a speed or another move): stop first, then start the move from rest.
  if (!move.joint && !arm.ik(move.pose, q)) return startMove(move);  // unreachable: protective stop now
  pending = move;
  if (!braking) setMotion(detail::makeJointBrake(hardDecel()), true);
  return {};
}

Expected<void> SimRobot::moveJ(const Joints& target, double speed, double acceleration) {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (!finite(target) || !std::isfinite(speed) || !std::isfinite(acceleration) || speed <= 0 || acceleration <= 0) {
      return makeError(ErrorCode::InvalidArgument,
                       "movej: joints, speed and acceleration must be finite; speed and acceleration > 0");
    }
    if (const std::string why = s.motionBlocker(); !why.empty()) {
      return makeError(ErrorCode::InvalidArgument, "movej refused: " + why);
    }
    const JointLimits& l = s.arm.limits;
    for (int i = 0; i < 6; ++i) {
      if (target[i] < l.positionMin[i] || target[i] > l.positionMax[i]) {
        const std::string reason = formatText("movej: joint %d target %.4f rad outside [%.4f, %.4f] rad", i + 1,
                                              target[i], l.positionMin[i], l.positionMax[i]);
        s.enterProtectiveStop(reason);
        return makeError(ErrorCode::Unreachable, reason);
      }
    }
    // UR clamps movej to the joint limits (leading axis); all UR5 joints share one limit.
    const double v = std::min(speed, *std::min_element(l.speed.begin(), l.speed.end()));
    const double a = std::min(acceleration, *std::min_element(l.acceleration.begin(), l.acceleration.end()));
    return s.commandMove(Impl::PendingMove{true, target, Pose::Identity(), v, a});
  });
}

Expected<void> SimRobot::moveL(const Pose& target, double speed, double acceleration) {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (!rotationValid(target) || !std::isfinite(speed) || !std::isfinite(acceleration) || speed <= 0 ||
        acceleration <= 0) {
      return makeError(ErrorCode::InvalidArgument,
                       "movel: pose must be finite with a proper rotation; speed and acceleration finite and > 0");
    }
    if (const std::string why = s.motionBlocker(); !why.empty()) {
      return makeError(ErrorCode::InvalidArgument, "movel refused: " + why);
    }
    return s.commandMove(Impl::PendingMove{false, {}, target, speed, acceleration});
  });
}

Expected<void> SimRobot::servoL(const Pose& target, double time, double lookahead, double gain) {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (!rotationValid(target) || !std::isfinite(time) || time < 0 || !(lookahead >= kLookaheadMin) ||
        !(lookahead <= kLookaheadMax) || !(gain >= kGainMin) || !(gain <= kGainMax)) {
      return makeError(
          ErrorCode::InvalidArgument,
          formatText("servoj: needs a finite pose, time >= 0, lookahead in [%.2f, %.2f] s, gain in [%.0f, %.0f]",
                     kLookaheadMin, kLookaheadMax, kGainMin, kGainMax));
    }
    if (const std::string why = s.motionBlocker(); !why.empty()) {
      return makeError(ErrorCode::InvalidArgument, "servoj refused: " + why);
    }
    auto* servo = s.braking ? nullptr : dynamic_cast<detail::ServoMotion*>(s.motion.get());
    const Joints seed = servo ? servo->lastTarget() : s.q;
    std::string fault;
    const std::optional<Joints> qt = detail::followPose(s.arm, target, seed, "servoj", -1, fault);
    if (!qt) {
      s.enterProtectiveStop(fault);
      return makeError(ErrorCode::Unreachable, fault);
    }
    if (!servo) {
      auto m = std::make_unique<detail::ServoMotion>(s.q, s.qd);
      servo = m.get();
      s.pending.reset();
      s.setMotion(std::move(m));
    }
    if (auto r = servo->setTarget(*qt, time, lookahead, gain, s.now(), s.arm, s.dt); !r) {
      s.enterProtectiveStop(r.error().message);
      return makeError(ErrorCode::Unreachable, r.error().message);
    }
    return {};
  });
}

Expected<void> SimRobot::speedL(const Twist& xd, double acceleration, double time) {
  return m_impl->run([&]() -> Expected<void> {
    Impl& s = *m_impl;
    if (!finite(xd) || !std::isfinite(acceleration) || acceleration <= 0 || !std::isfinite(time) || time < 0) {
      return makeError(ErrorCode::InvalidArgument,
                       "speedl: twist, acceleration and time must be finite; acceleration > 0, time >= 0");
    }
    if (const std::string why = s.motionBlocker(); !why.empty()) {
      return makeError(ErrorCode::InvalidArgument, "speedl refused: " + why);
    }
    auto* speed = s.braking ? nullptr : dynamic_cast<detail::SpeedMotion*>(s.motion.get());
    if (speed && speed->isStop()) speed = nullptr;
    if (!speed) {
      // Continue from the current tool twist (in slider-unscaled units) so that the speed is continuous.
      Twist current = s.tcpTwist();
      for (double& c : current) c = s.scaling > 1e-9 ? c / s.scaling : 0.0;
      auto m = std::make_unique<detail::SpeedMotion>(s.arm.tcp(s.q), current, false);
      speed = m.get();
      s.pending.reset();
      s.setMotion(std::move(m));
    }
    speed->setTarget(xd, acceleration, time, s.now());
    return {};
  });
}

void SimRobot::stopL(double deceleration) {
  m_impl->run([&] {
    Impl& s = *m_impl;
    s.pending.reset();
    if (s.braking || (!s.motion && s.atRest())) return;  // already braking in joint space, or at rest
    const bool singular = std::abs(s.arm.tcpJacobian(s.q).determinant()) < 1e-6;
    if (!std::isfinite(deceleration) || deceleration <= 0 || singular) {
      s.brake(s.hardDecel());
      return;
    }
    auto m = std::make_unique<detail::SpeedMotion>(s.arm.tcp(s.q), s.tcpTwist(), true);
    m->setTarget(Twist{}, deceleration, 0, s.now());
    s.setMotion(std::move(m));
  });
}

void SimRobot::stopJ(double deceleration) {
  m_impl->run([&] {
    Impl& s = *m_impl;
    s.pending.reset();
    if (s.braking || (!s.motion && s.atRest())) return;
    const double aMax = s.hardDecel();
    const double a = std::isfinite(deceleration) && deceleration > 0 ? std::min(deceleration, aMax) : aMax;
    s.brake(a);
  });
}

}  // namespace skinlaser::sim
