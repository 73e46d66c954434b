#include "sim_robot_motion.hpp"

#include <algorithm>
#include <cmath>

#include "pipeline/text_format.hpp"

namespace skinlaser::sim::detail {
namespace {

constexpr double kPi = std::numbers::pi;

class JointMove : public Motion {
 public:
  JointMove(const Joints& from, const Joints& to, double speed, double accel) : m_from(from), m_to(to) {
    double leading = 0;
    for (int i = 0; i < 6; ++i) leading = std::max(leading, std::abs(to[i] - from[i]));
    m_profile = Trapezoid::plan(leading, speed, accel);
  }
  MotionOutput step(const MotionInput& in) override {
    m_tau += in.scaling * in.dt;
    MotionOutput out;
    const double lambda = m_profile.distance > 0 ? m_profile.position(m_tau) / m_profile.distance : 1.0;
    for (int i = 0; i < 6; ++i) out.q[i] = m_from[i] + lambda * (m_to[i] - m_from[i]);
    if (m_tau >= m_profile.duration) {
      out.q = m_to;
      out.status = MotionOutput::Status::Done;
    }
    return out;
  }

 private:
  Joints m_from, m_to;
  Trapezoid m_profile;
  double m_tau = 0;
};

class LinearMove : public Motion {
 public:
  LinearMove(const Pose& from, const Pose& to, double speed, double accel)
      : m_p0(from.translation()), m_p1(to.translation()), m_r0(from.linear()), m_r1(to.linear()), m_target(to) {
    if (m_r0.dot(m_r1) < 0) m_r1.coeffs() = -m_r1.coeffs();  // shortest way round
    const double linear = (m_p1 - m_p0).norm();
    const double angle = m_r0.angularDistance(m_r1);
    m_profile = Trapezoid::plan(std::max(linear, kMoveLRotationRadius * angle), speed, accel);
  }
  MotionOutput step(const MotionInput& in) override {
    m_tau += in.scaling * in.dt;
    MotionOutput out;
    const bool last = m_tau >= m_profile.duration;
    const double lambda = last || m_profile.distance <= 0 ? 1.0 : m_profile.position(m_tau) / m_profile.distance;
    Pose pose = m_target;
    if (!last) {
      pose = makePose(m_r0.slerp(lambda, m_r1).toRotationMatrix(), m_p0 + lambda * (m_p1 - m_p0));
    }
    const std::optional<Joints> q = followPose(in.arm, pose, in.q, "movel", lambda, out.fault);
    if (!q) {
      out.status = MotionOutput::Status::Fault;
      return out;
    }
    out.q = *q;
    if (last) out.status = MotionOutput::Status::Done;
    return out;
  }

 private:
  Eigen::Vector3d m_p0, m_p1;
  Eigen::Quaterniond m_r0, m_r1;
  Pose m_target;
  Trapezoid m_profile;
  double m_tau = 0;
};

class JointBrake : public Motion {
 public:
  explicit JointBrake(double decel) : m_decel(decel) {}
  MotionOutput step(const MotionInput& in) override {
    double leading = 0;
    for (double v : in.qd) leading = std::max(leading, std::abs(v));
    MotionOutput out;
    out.q = in.q;
    const double stopTime = leading / m_decel;
    if (stopTime <= in.dt) {
      out.status = MotionOutput::Status::Done;  // the last bit of speed goes within this cycle
      return out;
    }
    const double keep = 1.0 - in.dt / stopTime;
    for (int i = 0; i < 6; ++i) out.q[i] = in.q[i] + keep * in.qd[i] * in.dt;
    return out;
  }
  bool isStop() const override { return true; }

 private:
  double m_decel;
};

}  // namespace

Eigen::Matrix<double, 6, 6> Arm::tcpJacobian(const Joints& q) const {
  Eigen::Matrix<double, 6, 6> J = jacobian(q, dh);
  const Pose flange = forwardKinematics(q, dh);
  const Eigen::Vector3d r = flange.linear() * T_E_T.translation();  // flange origin -> TCP, base frame
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d w = J.block<3, 1>(3, i);
    J.block<3, 1>(0, i) += w.cross(r);
  }
  return J;
}

std::optional<Joints> Arm::ik(const Pose& T_B_T, const Joints& seed) const {
  return closestIkSolution(T_B_T * T_E_T.inverse(), seed, dh);
}

std::optional<Joints> followPose(const Arm& arm, const Pose& pose, const Joints& q, const char* what, double progress,
                                 std::string& fault) {
  const std::optional<Joints> s = arm.ik(pose, q);
  if (!s) {
    const Eigen::Vector3d p = pose.translation();
    const std::string where = progress >= 0 ? formatText(" at %.0f%% of the path", 100 * progress) : std::string();
    fault =
        formatText("%s: inverse kinematics failed%s (TCP %.4f %.4f %.4f m)", what, where.c_str(), p.x(), p.y(), p.z());
    return std::nullopt;
  }
  for (int i = 0; i < 6; ++i) {
    const double step = (*s)[i] - q[i];
    if (std::abs(step) > kPi && std::abs(wrapToPi(step)) < kPi / 2) {
      fault = formatText("%s: joint %d would pass its position limit (%.4f rad)", what, i + 1, q[i] + wrapToPi(step));
      return std::nullopt;
    }
  }
  return s;
}

Trapezoid Trapezoid::plan(double distance, double speed, double accel) {
  Trapezoid t;
  t.distance = std::max(distance, 0.0);
  t.speed = speed;
  t.accel = accel;
  if (t.distance <= 0) return t;
  if (t.distance >= speed * speed / accel) {
    t.vPeak = speed;
    t.tAccel = speed / accel;
    t.duration = 2 * t.tAccel + (t.distance - speed * speed / accel) / speed;
  } else {
    t.vPeak = std::sqrt(t.distance * accel);
    t.tAccel = t.vPeak / accel;
    t.duration = 2 * t.tAccel;
  }
  return t;
}

double Trapezoid::position(double t) const {
  if (t <= 0) return 0;
  if (t >= duration) return distance;
  if (t < tAccel) return 0.5 * accel * t * t;
  const double tDecel = duration - tAccel;
  if (t <= tDecel) return 0.5 * accel * tAccel * tAccel + vPeak * (t - tAccel);
  const double r = duration - t;
  return distance - 0.5 * accel * r * r;
}

std::unique_ptr<Motion> makeJointMove(const Joints& from, const Joints& to, double speed, double accel) {
  return std::make_unique<JointMove>(from, to, speed, accel);
}
std::unique_ptr<Motion> makeLinearMove(const Pose& from, const Pose& to, double speed, double accel) {
  return std::make_unique<LinearMove>(from, to, speed, accel);
}
std::unique_ptr<Motion> makeJointBrake(double decel) {
  return std::make_unique<JointBrake>(decel);
}

}  // namespace skinlaser::sim::detail
