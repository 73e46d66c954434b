#include "pipeline/treatment_motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <span>

namespace skinlaser {
namespace {

/// Where the tool may back away from a shot, `distance` out: along the skin's outward normal, else (the
/// arm near full stretch, above the forehead, where going out along the normal stretches it further)
/// turned 30 and then 60 degrees from the normal towards the shoulder, which shortens the reach. Every one
/// leaves the skin.
std::vector<Eigen::Vector3d> retreatDirections(const PlannedShot& shot, const DhParams& dh) {
  const Eigen::Vector3d n = shot.normal.normalized();
  std::vector<Eigen::Vector3d> out{n};
  const Eigen::Vector3d shoulder(0.0, 0.0, dh.d[0]);
  Eigen::Vector3d in = shoulder - shot.pose.T_B_E.translation();
  in -= in.dot(n) * n;  // the part across the normal
  if (in.norm() < 1e-9) return out;
  in.normalize();
  for (const double deg : {30.0, 60.0}) {
    const double a = deg * std::numbers::pi / 180.0;
    out.push_back(std::cos(a) * n + std::sin(a) * in);
  }
  return out;
}

/// The flange poses the tool may back away to from a shot, in the order they are tried: each retreat
/// direction at each of `distances`; then, for a shot beside a wrist singularity (where every way out
/// moves the wrist's axis onto the beam), the focal point straight out along the normal while the tool
/// turns about it by 5 or 10 degrees, about one of 8 axes across the beam.
std::vector<Pose> retreatPoses(const PlannedShot& shot, const DhParams& dh, std::span<const double> distances,
                               const Pose& T_E_L) {
  std::vector<Pose> out;
  for (const Eigen::Vector3d& direction : retreatDirections(shot, dh)) {
    for (const double d : distances) {
      Pose T = shot.pose.T_B_E;
      T.translation() += d * direction;
      out.push_back(T);
    }
  }
  const Eigen::Matrix3d& R = shot.pose.T_B_E.linear();
  const Eigen::Vector3d pL = T_E_L.translation(), focus = shot.pose.T_B_E * pL;
  const Eigen::Vector3d beam = R * T_E_L.linear().col(2), u = beam.unitOrthogonal(), v = beam.cross(u);
  const Eigen::Vector3d n = shot.normal.normalized();
  for (const double deg : {5.0, 10.0}) {
    for (int k = 0; k < 8; ++k) {
      const double phi = 2 * std::numbers::pi * k / 8;
      const Eigen::Matrix3d turned =
          Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, std::cos(phi) * u + std::sin(phi) * v) * R;
      for (const double d : distances) out.push_back(makePose(turned, focus + d * n - turned * pL));
    }
  }
  return out;
}

std::string shotName(const std::string& region, std::size_t i) {
  return region + ": shot " + std::to_string(i + 1);
}

class Planner {
 public:
  Planner(const TreatmentMotionParams& params, TreatmentMotion& out) : m_p(params), m_out(out) {}

  Expected<Joints> line(const Pose& from, const Pose& to, const Joints& start, double speed, std::size_t region,
                        std::optional<std::size_t> shot, const std::string& what) {
    auto piece = planCheckedLine(from, to, start, speed, m_p);
    if (!piece) return makeError(piece.error().code, what + ": " + piece.error().message);
    push(*piece, region, shot, what);
    return piece->move.end;
  }

  void push(const LinearPiece& piece, std::size_t region, std::optional<std::size_t> shot, const std::string& what) {
    MotionStep step;
    step.kind = MotionStep::Kind::Linear;
    step.q = piece.move.end;
    step.T_B_E = piece.to;
    step.speed = piece.move.speed;
    step.acceleration = piece.move.acceleration;
    step.region = region;
    step.shot = shot;
    step.what = what;
    m_out.steps.push_back(step);
    m_out.pathLength += piece.move.pathLength;
  }

  void joint(const Joints& q, std::size_t region, const std::string& what) {
    MotionStep step;
    step.kind = MotionStep::Kind::Joint;
    step.q = q;
    step.T_B_E = forwardKinematics(q, m_p.line.dh);
    step.speed = m_p.jointSpeed;
    step.acceleration = m_p.jointAcceleration;
    step.region = region;
    step.what = what;
    m_out.steps.push_back(step);
  }

  /// Joint move to the shot's approach pose, then straight down to the shot; where the approach pose or the
  /// line down cannot be used (the arm near full stretch above the forehead, the wrist beside its
  /// singularity), the other retreat poses are tried.
  Expected<Joints> approach(const PlannedShot& shot, std::size_t region, std::size_t index, const std::string& name,
                            const std::string& what) {
    std::optional<Error> first;
    for (const Pose& above : retreatPoses(shot, m_p.line.dh, backOffDistances(), m_p.T_E_L)) {
      auto q = findReachable(above, *shot.joints, m_p.line.limits, m_p.approachMargins, m_p.line.dh);
      if (!q) {
        if (!first) first = Error{q.error().code, "approach pose: " + q.error().message};
        continue;
      }
      const std::size_t before = m_out.steps.size();
      joint(*q, region, name + ": " + what);
      auto down = line(above, shot.pose.T_B_E, *q, m_p.toolSpeed, region, index, shotName(name, index));
      if (down) return down;
      m_out.steps.resize(before);
      if (!first) first = down.error();
    }
    return makeError(first->code, name + ": approach of shot " + std::to_string(index + 1) + ": " + first->message);
  }

  Expected<Joints> shotToShot(const PlannedShot& a, const PlannedShot& b, const Joints& start, std::size_t region,
                              std::size_t index, const std::string& what) {
    auto pieces = planShotToShot(a.pose.T_B_E, b.pose.T_B_E, start, m_p);
    if (!pieces) return makeError(pieces.error().code, what + ": " + pieces.error().message);
    const std::size_t n = pieces->size();
    for (std::size_t k = 0; k < n; ++k) {
      push((*pieces)[k], region, k + 1 == n ? std::optional(index) : std::nullopt,
           n == 1 ? what : what + " (piece " + std::to_string(k + 1) + " of " + std::to_string(n) + ")");
    }
    if (n > 1) ++m_out.split;
    return pieces->back().move.end;
  }

  /// A straight move back out along the shot's normal (closer distances, then the other retreat poses,
  /// tried when the full one fails).
  Expected<void> backOut(const PlannedShot& shot, const Joints& q, std::size_t region, const std::string& what) {
    std::optional<Error> first;
    for (const Pose& out : retreatPoses(shot, m_p.line.dh, backOffDistances(), m_p.T_E_L)) {
      auto moved = line(shot.pose.T_B_E, out, q, m_p.toolSpeed, region, std::nullopt, what);
      if (moved) return {};
      if (!first) first = moved.error();
    }
    return tl::unexpected(*first);
  }

  Expected<void> region(const RegionPlan& plan, std::size_t region) {
    std::vector<std::size_t> reachable;
    for (std::size_t i = 0; i < plan.shots.size(); ++i)
      if (plan.shots[i].joints) reachable.push_back(i);
    if (reachable.empty()) return {};
    const std::string& name = plan.name;
    auto q = approach(plan.shots[reachable.front()], region, reachable.front(), name, "approach");
    if (!q) return tl::unexpected(q.error());
    ++m_out.shots;
    for (std::size_t k = 1; k < reachable.size(); ++k) {
      const PlannedShot& a = plan.shots[reachable[k - 1]];
      const PlannedShot& b = plan.shots[reachable[k]];
      const std::size_t before = m_out.steps.size();
      auto next = shotToShot(a, b, *q, region, reachable[k], shotName(name, reachable[k]));
      if (next) {
        double v = m_p.toolSpeed;
        for (std::size_t i = before; i < m_out.steps.size(); ++i) v = std::min(v, m_out.steps[i].speed);
        if (v < m_p.toolSpeed * (1 - 1e-9)) ++m_out.slowed;
        m_out.slowestSpeed = std::min(m_out.slowestSpeed, v);
      } else {
        m_out.steps.resize(before);
        // No straight way: out along the normal, round in joint space, down again.
        auto out = backOut(a, *q, region,
                           shotName(name, reachable[k - 1]) + ": back out for a hop (" + next.error().message + ")");
        if (!out) return tl::unexpected(out.error());
        next = approach(b, region, reachable[k], name, "hop to shot " + std::to_string(reachable[k] + 1));
        if (!next) return tl::unexpected(next.error());
        ++m_out.hops;
      }
      q = next;
      ++m_out.shots;
    }
    const PlannedShot& last = plan.shots[reachable.back()];
    return backOut(last, *q, region, name + ": retract");
  }

 private:
  /// The approach distance, then closer ones (half, a fifth) for poses near the edge of the reach.
  std::array<double, 3> backOffDistances() const {
    return {m_p.approachDistance, 0.5 * m_p.approachDistance, 0.2 * m_p.approachDistance};
  }

  const TreatmentMotionParams& m_p;
  TreatmentMotion& m_out;
};

}  // namespace

Expected<TreatmentMotion> planTreatmentMotion(const ShotPlan& plan, const Joints& startJoints,
                                              const TreatmentMotionParams& params) {
  if (auto valid = validateMotionParams(params); !valid)
    return makeError(ErrorCode::InvalidArgument, "treatment motion: " + valid.error().message);
  TreatmentMotion out;
  out.slowestSpeed = params.toolSpeed;
  Planner planner(params, out);
  for (std::size_t r = 0; r < plan.regions.size(); ++r) {
    if (auto ok = planner.region(plan.regions[r], r); !ok) return tl::unexpected(ok.error());
  }
  if (out.shots == 0) return makeError(ErrorCode::InvalidArgument, "treatment motion: the plan has no reachable shot");
  planner.joint(startJoints, plan.regions.size(), "return to the start pose");
  return out;
}

}  // namespace skinlaser
