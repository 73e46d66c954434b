#include "pipeline/ur5_kinematics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "pipeline/text_format.hpp"

namespace skinlaser {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kIkRange = 2 * std::numbers::pi;  // solutions are wrapped into [-kIkRange, kIkRange]
constexpr double kBoundaryTolerance = 1e-10;       // rounding slack at the workspace boundary (cos, disc)
constexpr double kWristDegenerate = 1e-12;         // |sin q5| below this: q6 is free

/// A_i from the cosines and sines of its joint angle and twist.
Pose dhTransform(double ct, double st, double d, double a, double ca, double sa) {
  Pose A = Pose::Identity();
  A.matrix() << ct, -st * ca, st * sa, a * ct,  //
      st, ct * ca, -ct * sa, a * st,            //
      0, sa, ca, d,                             //
      0, 0, 0, 1;
  return A;
}

Pose dhJoint(const DhParams& dh, int i, double theta) {
  return dhTransform(std::cos(theta), std::sin(theta), dh.d[i], dh.a[i], std::cos(dh.alpha[i]), std::sin(dh.alpha[i]));
}

bool isFinite(const Pose& T) {
  return T.matrix().allFinite();
}

double jointDistance2(const Joints& a, const Joints& b) {
  double s = 0;
  for (int i = 0; i < 6; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s;
}

// Branch of `q` (any 2*pi multiple) nearest `seed`, kept inside [-kIkRange, kIkRange].
double nearestBranch(double q, double seed) {
  double r = q + kTwoPi * std::round((seed - q) / kTwoPi);
  while (r > kIkRange) r -= kTwoPi;
  while (r < -kIkRange) r += kTwoPi;
  return r;
}

}  // namespace

DhParams DhParams::ur5() {
  DhParams p;
  p.a = {0.0, -0.425, -0.39225, 0.0, 0.0, 0.0};
  p.d = {0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823};
  p.alpha = {std::numbers::pi / 2, 0.0, 0.0, std::numbers::pi / 2, -std::numbers::pi / 2, 0.0};
  return p;
}

double wrapToPi(double angle) {
  if (angle > -std::numbers::pi && angle <= std::numbers::pi) return angle;  // what remainder would give
  double r = std::remainder(angle, kTwoPi);                                  // [-pi, pi]
  if (r <= -std::numbers::pi) r += kTwoPi;
  return r;
}

std::array<Pose, 7> jointFrames(const Joints& q, const DhParams& dh) {
  std::array<Pose, 7> frames;
  frames[0] = Pose::Identity();
  for (int i = 0; i < 6; ++i) frames[i + 1] = frames[i] * dhJoint(dh, i, q[i] + dh.thetaOffset[i]);
  return frames;
}

Pose forwardKinematics(const Joints& q, const DhParams& dh) {
  return jointFrames(q, dh)[6];
}

Eigen::Matrix<double, 6, 6> jacobian(const Joints& q, const DhParams& dh) {
  const std::array<Pose, 7> frames = jointFrames(q, dh);
  const Eigen::Vector3d pe = frames[6].translation();
  Eigen::Matrix<double, 6, 6> J;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d z = frames[i].linear().col(2);
    const Eigen::Vector3d p = frames[i].translation();
    J.block<3, 1>(0, i) = z.cross(pe - p);
    J.block<3, 1>(3, i) = z;
  }
  return J;
}

namespace {

/// At most 8 solutions, without allocating (inverse kinematics runs on every sample of every checked move).
struct Solutions {
  std::array<Joints, 8> q;
  std::size_t size = 0;
  Joints* begin() { return q.data(); }
  Joints* end() { return q.data() + size; }
  const Joints* begin() const { return q.data(); }
  const Joints* end() const { return q.data() + size; }
  bool empty() const { return size == 0; }
  void push_back(const Joints& j) { q[size++] = j; }
};

/// The distinct solutions, nearest `seed` first.
Solutions solveIk(const Pose& T, const Joints& seed, const DhParams& dh) {
  Solutions solutions;
  if (!isFinite(T)) return solutions;
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d p = T.translation();
  const double a2 = dh.a[1], a3 = dh.a[2], d4 = dh.d[3], d6 = dh.d[5];

  // q1: the wrist point p05 lies at distance d4 from the base axis along z1 = (s1, -c1, 0).
  const Eigen::Vector3d p05 = p - d6 * R.col(2);
  const double rxy2 = p05.x() * p05.x() + p05.y() * p05.y();
  double disc = rxy2 - d4 * d4;
  if (disc < -kBoundaryTolerance) return solutions;
  disc = std::max(disc, 0.0);
  const double phi = std::atan2(p05.y(), p05.x());
  // The twists' cosines and sines of the joints whose transforms are undone below.
  std::array<double, 6> ca{}, sa{};
  for (const int i : {0, 4, 5}) {
    ca[i] = std::cos(dh.alpha[i]);
    sa[i] = std::sin(dh.alpha[i]);
  }
  auto joint = [&](int i, double theta) {
    return dhTransform(std::cos(theta), std::sin(theta), dh.d[i], dh.a[i], ca[i], sa[i]);
  };

  for (const double shoulder : {1.0, -1.0}) {
    const double th1 = phi + std::atan2(d4, shoulder * std::sqrt(disc));
    const double s1 = std::sin(th1), c1 = std::cos(th1);
    const Pose T1E = dhTransform(c1, s1, dh.d[0], dh.a[0], ca[0], sa[0]).inverse() * T;
    // z1 expressed in the flange frame is (s5 c6, -s5 s6, c5).
    const double vx = R(0, 0) * s1 - R(1, 0) * c1;
    const double vy = R(0, 1) * s1 - R(1, 1) * c1;
    const double vz = R(0, 2) * s1 - R(1, 2) * c1;
    const double s5abs = std::hypot(vx, vy);
    for (const double wrist : {1.0, -1.0}) {
      const double th5 = std::atan2(wrist * s5abs, vz);
      const double th6 = s5abs < kWristDegenerate ? seed[5] + dh.thetaOffset[5] : std::atan2(-vy * wrist, vx * wrist);
      // Planar 2-3-4 chain in frame 1.
      const Pose T14 = T1E * joint(5, th6).inverse() * joint(4, th5).inverse();
      const double x = T14.translation().x(), y = T14.translation().y();
      double c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2 * a2 * a3);
      if (std::abs(c3) > 1 + kBoundaryTolerance) continue;
      c3 = std::clamp(c3, -1.0, 1.0);
      const double s3abs = std::sqrt(std::max(0.0, 1 - c3 * c3));
      const double th234 = std::atan2(T14.linear()(1, 0), T14.linear()(0, 0));
      for (const double elbow : {1.0, -1.0}) {
        const double s3 = elbow * s3abs;
        const double th3 = std::atan2(s3, c3);
        const double th2 = std::atan2(y, x) - std::atan2(a3 * s3, a2 + a3 * c3);
        const double th4 = th234 - th2 - th3;
        const std::array<double, 6> th = {th1, th2, th3, th4, th5, th6};
        Joints q;
        for (int i = 0; i < 6; ++i) q[i] = nearestBranch(wrapToPi(th[i] - dh.thetaOffset[i]), seed[i]);
        const bool duplicate = std::any_of(solutions.begin(), solutions.end(),
                                           [&](const Joints& s) { return jointDistance2(s, q) < 1e-20; });
        if (!duplicate) solutions.push_back(q);
      }
    }
  }
  std::sort(solutions.begin(), solutions.end(),
            [&](const Joints& a, const Joints& b) { return jointDistance2(a, seed) < jointDistance2(b, seed); });
  return solutions;
}

}  // namespace

std::vector<Joints> inverseKinematics(const Pose& T, const Joints& seed, const DhParams& dh) {
  const Solutions solutions = solveIk(T, seed, dh);
  return {solutions.begin(), solutions.end()};
}

std::optional<Joints> closestIkSolution(const Pose& T_B_E, const Joints& seed, const DhParams& dh) {
  const std::vector<Joints> solutions = inverseKinematics(T_B_E, seed, dh);
  if (solutions.empty()) return std::nullopt;
  return solutions.front();
}

SingularityMeasure singularityDistances(const Joints& q, const DhParams& dh) {
  SingularityMeasure m;
  std::array<double, 6> th;
  for (int i = 0; i < 6; ++i) th[i] = q[i] + dh.thetaOffset[i];
  m.wrist = std::abs(std::sin(th[4]));
  m.elbow = std::abs(std::sin(th[2]));
  // The wrist point (origin of frame 5) along x1, the horizontal axis normal to the plane of z0 and z1. In
  // frame 1 joints 2 and 3 turn about z1 and frame 4 is turned by th2 + th3 + th4 about it, then by
  // alpha4 = pi/2 about x: the wrist point lies a2 (c2, s2) + a3 (c23, s23) + d4 z1 + d5 (s234, -c234) from
  // the origin of frame 1.
  const double th23 = th[1] + th[2], th234 = th23 + th[3];
  m.shoulder = std::abs(dh.a[1] * std::cos(th[1]) + dh.a[2] * std::cos(th23) + dh.d[4] * std::sin(th234));
  return m;
}

namespace {

bool clearOf(const SingularityMeasure& m, const SingularityMargins& margins) {
  return m.wrist >= margins.wrist && m.elbow >= margins.elbow && m.shoulder >= margins.shoulder;
}

}  // namespace

SingularityMeasure singularityMeasure(const Joints& q, const DhParams& dh) {
  SingularityMeasure m = singularityDistances(q, dh);
  m.manipulability = std::abs(jacobian(q, dh).determinant());
  return m;
}

namespace {

Expected<Joints> reachableSolution(const Pose& T_B_E, const Joints& seed, const JointLimits& limits,
                                   const SingularityMargins& margins, const DhParams& dh, bool anyBranch) {
  if (!isFinite(T_B_E)) return makeError(ErrorCode::InvalidArgument, "pose is not finite (NaN or Inf)");
  for (double s : seed) {
    if (!std::isfinite(s)) return makeError(ErrorCode::InvalidArgument, "seed joints are not finite");
  }
  const Solutions solutions = solveIk(T_B_E, seed, dh);
  if (solutions.empty()) {
    const Eigen::Vector3d p05 = T_B_E.translation() - dh.d[5] * T_B_E.linear().col(2);
    const double axisDistance = std::hypot(p05.x(), p05.y());
    if (axisDistance < std::abs(dh.d[3])) {
      return makeError(ErrorCode::Unreachable,
                       formatText("out of reach: wrist point %.4f m from the base axis, closer than d4 = %.4f m",
                                  axisDistance, std::abs(dh.d[3])));
    }
    const double reach = std::abs(dh.a[1]) + std::abs(dh.a[2]);
    return makeError(
        ErrorCode::Unreachable,
        formatText("out of reach: no inverse-kinematics solution (wrist point %.4f m from the base origin, "
                   "arm reach %.4f m)",
                   p05.norm(), reach));
  }
  // Among the solutions, shifted by 2*pi where that brings a joint inside its limits: the nearest one (which
  // must be clear of the singularities), or with anyBranch the nearest of those that are clear.
  Solutions inside;
  int limitJoint = -1;
  double limitValue = 0;
  for (Joints q : solutions) {
    bool within = true;
    for (int i = 0; i < 6 && within; ++i) {
      if (q[i] < limits.positionMin[i]) q[i] += kTwoPi;
      if (q[i] > limits.positionMax[i]) q[i] -= kTwoPi;
      if (q[i] < limits.positionMin[i] || q[i] > limits.positionMax[i]) {
        within = false;
        if (limitJoint < 0) {
          limitJoint = i;
          limitValue = q[i];
        }
      }
    }
    if (within) inside.push_back(q);
  }
  std::stable_sort(inside.begin(), inside.end(),
                   [&](const Joints& a, const Joints& b) { return jointDistance2(a, seed) < jointDistance2(b, seed); });
  for (const Joints& q : inside) {
    if (clearOf(singularityDistances(q, dh), margins)) return q;
    if (!anyBranch) break;  // the nearest is the one to follow
  }
  const std::optional<Joints> nearestInside = inside.empty() ? std::nullopt : std::optional(inside.q[0]);
  if (!nearestInside) {
    return makeError(
        ErrorCode::Unreachable,
        formatText("joint limit: joint %d needs %.4f rad, outside [%.4f, %.4f] rad in every solution", limitJoint + 1,
                   limitValue, limits.positionMin[limitJoint], limits.positionMax[limitJoint]));
  }
  const SingularityMeasure m = singularityDistances(*nearestInside, dh);
  const std::string where = anyBranch ? " in every solution" : "";
  if (m.wrist < margins.wrist) {
    return makeError(ErrorCode::Unreachable,
                     formatText("wrist singularity: |sin q5| = %.4f < %.4f", m.wrist, margins.wrist) + where);
  }
  if (m.elbow < margins.elbow) {
    return makeError(ErrorCode::Unreachable,
                     formatText("elbow singularity: |sin q3| = %.4f < %.4f", m.elbow, margins.elbow) + where);
  }
  return makeError(ErrorCode::Unreachable,
                   formatText("shoulder singularity: wrist point %.4f m from the shoulder plane < %.4f m", m.shoulder,
                              margins.shoulder) +
                       where);
}

}  // namespace

Expected<Joints> checkReachable(const Pose& T_B_E, const Joints& seed, const JointLimits& limits,
                                const SingularityMargins& margins, const DhParams& dh) {
  return reachableSolution(T_B_E, seed, limits, margins, dh, false);
}

Expected<Joints> findReachable(const Pose& T_B_E, const Joints& seed, const JointLimits& limits,
                               const SingularityMargins& margins, const DhParams& dh) {
  return reachableSolution(T_B_E, seed, limits, margins, dh, true);
}

}  // namespace skinlaser
