// The streaming motions of the simulated robot: servoj/servol tracking and speedl/stopl.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim_robot_motion.hpp"

namespace skinlaser::sim::detail {
namespace {

// rad, rad/s: closer than this the servo snaps onto its target and holds. Well above the rounding of joint
// angles (1e-16 rad) that would otherwise keep the tracker dithering, far below any physical effect.
constexpr double kHoldEpsilon = 1e-9;

}  // namespace

ServoMotion::ServoMotion(const Joints& q, const Joints& qd) : m_start(q), m_end(q), m_velocity(qd) {}

Joints ServoMotion::reference(double t, Joints* velocity) const {
  Joints r = m_end, v{};
  if (m_rampTime > 0 && t < m_t0 + m_rampTime) {
    const double lambda = std::max(0.0, (t - m_t0) / m_rampTime);
    for (int i = 0; i < 6; ++i) {
      r[i] = m_start[i] + lambda * (m_end[i] - m_start[i]);
      v[i] = (m_end[i] - m_start[i]) / m_rampTime;
    }
  }
  if (velocity) *velocity = v;
  return r;
}

Expected<void> ServoMotion::setTarget(const Joints& target, double time, double lookahead, double gain, double now,
                                      const Arm& arm, double dt) {
  const double rampTime = std::max(time, dt);
  const Joints from = reference(now, nullptr);
  for (int i = 0; i < 6; ++i) {
    const double speed = std::abs(target[i] - from[i]) / rampTime;
    if (speed > arm.limits.speed[i] * (1 + 1e-9)) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "servoj: joint %d target needs %.3f rad/s, above the %.3f rad/s speed limit",
                    i + 1, speed, arm.limits.speed[i]);
      return makeError(ErrorCode::InvalidArgument, buf);
    }
  }
  m_start = from;
  m_end = target;
  m_t0 = now;
  m_rampTime = rampTime;
  m_omega = std::min({std::sqrt(gain), 2.0 / lookahead, 0.3 / dt});
  m_holding = false;
  return {};
}

MotionOutput ServoMotion::step(const MotionInput& in) {
  Joints rd;
  const Joints r = reference(in.time, &rd);
  MotionOutput out;
  bool settled = in.time >= m_t0 + m_rampTime;
  const double w = m_omega;
  // The tracker keeps its own velocity: the finite difference of rounded joint angles would feed
  // quantisation noise back into the loop. Where a joint would exceed its acceleration or speed limit,
  // all six are scaled by the same factor: the joints keep moving together, so the tool keeps to the path
  // between its targets instead of cutting a corner when one joint saturates before the others.
  Joints a{}, v{};
  double aScale = 1, vScale = 1;
  for (int i = 0; i < 6; ++i) {
    a[i] = w * w * (r[i] - in.q[i]) + 2 * w * (rd[i] - m_velocity[i]);
    const double aMax = in.arm.limits.acceleration[i];
    if (std::abs(a[i]) > aMax) aScale = std::min(aScale, aMax / std::abs(a[i]));
  }
  for (int i = 0; i < 6; ++i) {
    v[i] = m_velocity[i] + aScale * a[i] * in.dt;
    const double vMax = in.arm.limits.speed[i] * in.scaling;
    if (std::abs(v[i]) > vMax) vScale = std::min(vScale, vMax / std::abs(v[i]));
  }
  for (int i = 0; i < 6; ++i) {
    m_velocity[i] = vScale * v[i];
    out.q[i] = in.q[i] + m_velocity[i] * in.dt;
    settled = settled && std::abs(r[i] - out.q[i]) < kHoldEpsilon && std::abs(m_velocity[i]) < kHoldEpsilon;
  }
  if (settled) {
    out.q = r;  // snap the last nanoradian so that the robot reports steady
    m_velocity = {};
  }
  m_holding = settled;
  return out;
}

SpeedMotion::SpeedMotion(const Pose& start, const Twist& current, bool stop) : m_pose(start), m_stop(stop) {
  for (int i = 0; i < 6; ++i) m_v[i] = current[i];
  m_target.setZero();
}

void SpeedMotion::setTarget(const Twist& xd, double accel, double time, double now) {
  for (int i = 0; i < 6; ++i) m_target[i] = xd[i];
  m_accel = accel;
  m_endTime = time > 0 ? now + time : -1;
}

MotionOutput SpeedMotion::step(const MotionInput& in) {
  if (m_endTime >= 0 && in.time >= m_endTime - 1e-12) m_target.setZero();
  // Ramp the linear and angular parts towards the target, each by at most accel * dt.
  for (int part = 0; part < 6; part += 3) {
    Eigen::Vector3d d = m_target.segment<3>(part) - m_v.segment<3>(part);
    const double n = d.norm(), maxStep = m_accel * in.dt;
    if (n > maxStep) d *= maxStep / n;
    m_v.segment<3>(part) += d;
  }
  const double scale = m_stop ? 1.0 : in.scaling;
  const Eigen::Vector3d v = scale * m_v.head<3>(), w = scale * m_v.tail<3>();
  m_pose.translation() += v * in.dt;
  if (w.norm() > 0) {
    m_pose.linear() = Eigen::AngleAxisd(w.norm() * in.dt, w.normalized()).toRotationMatrix() * m_pose.linear();
  }
  MotionOutput out;
  const std::optional<Joints> q = followPose(in.arm, m_pose, in.q, m_stop ? "stopl" : "speedl", -1, out.fault);
  if (!q) {
    out.status = MotionOutput::Status::Fault;
    return out;
  }
  out.q = *q;
  if (m_target.isZero(0) && m_v.isZero(0)) out.status = MotionOutput::Status::Done;
  return out;
}

}  // namespace skinlaser::sim::detail
