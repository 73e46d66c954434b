#include "pipeline/treatment_motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace skinlaser {
namespace {

Pose backedOff(const PlannedShot& shot, double distance, const Eigen::Vector3d& direction) {
  Pose T = shot.pose.T_B_E;
  T.translation() += distance * direction;
  return T;
}

/// Where the tool may back away from a shot: along the skin's outward normal, else (the arm near full
/// stretch, above the forehead, where going out along the normal stretches it further) turned 30 and then
/// 60 degrees from the normal towards the shoulder, which shortens the reach. Every one leaves the skin.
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

std::string shotName(const std::string& region, std::size_t i) {
  return region + ": shot " + std::to_string(i + 1);
}

class Planner {
 public:
  Planner(const TreatmentMotionParams& params, TreatmentMotion& out) : m_p(params), m_out(out) {}

  Expected<Joints> line(const Pose& from, const Pose& to, const Joints& start, double speed, std::size_t region,
                        std::optional<std::size_t> shot, const std::string& what) {
    LinearMoveParams lp = m_p.line;
    lp.speed = speed;
    lp.acceleration = m_p.toolAcceleration;
    auto move = planLinearMove(from, to, start, lp);
    if (!move) return makeError(move.error().code, what + ": " + move.error().message);
    // The line may pass nearer a singularity than its target may sit: the driver checks each target
    // before it sends movel.
    if (auto target = checkReachable(to, move->end, lp.limits, m_p.targetMargins, lp.dh); !target)
      return makeError(target.error().code, what + ": target: " + target.error().message);
    MotionStep step;
    step.kind = MotionStep::Kind::Linear;
    step.q = move->end;
    step.T_B_E = to;
    step.speed = move->speed;
    step.acceleration = move->acceleration;
    step.region = region;
    step.shot = shot;
    step.what = what;
    m_out.steps.push_back(step);
    m_out.pathLength += move->pathLength;
    return move->end;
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
  /// line down cannot be used (the arm near full stretch above the forehead), closer ones are tried.
  Expected<Joints> approach(const PlannedShot& shot, std::size_t region, std::size_t index, const std::string& name,
                            const std::string& what) {
    std::optional<Error> first;
    for (const Eigen::Vector3d& direction : retreatDirections(shot, m_p.line.dh)) {
      for (const double d : backOffDistances()) {
        const Pose above = backedOff(shot, d, direction);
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
    }
    return makeError(first->code, name + ": approach of shot " + std::to_string(index + 1) + ": " + first->message);
  }

  /// From shot a to shot b with the laser's focal point on the chord between them: the flange moves in a
  /// straight line while the tool turns, so its focal point (`T_E_L` out) bulges off the chord by
  /// |p_L| (1 - cos(theta / 2)) for a turn theta; the move is split into as many straight pieces (each
  /// ending with the focal point on the chord) as keep that within `focalTolerance`.
  Expected<Joints> shotToShot(const PlannedShot& a, const PlannedShot& b, const Joints& start, std::size_t region,
                              std::size_t index, const std::string& what) {
    const Eigen::Vector3d pL = m_p.T_E_L.translation();
    const Eigen::Quaterniond ra(a.pose.T_B_E.linear());
    Eigen::Quaterniond rb(b.pose.T_B_E.linear());
    if (ra.dot(rb) < 0) rb.coeffs() = -rb.coeffs();
    // The turn, about an axis fixed in the flange (slerp): the focal point swings on a circle round that
    // axis, as far out as its distance from the axis (none for a turn about the beam itself).
    const Eigen::AngleAxisd turn(ra.conjugate() * rb);
    const double theta = turn.angle(), swing = pL.cross(turn.axis()).norm();
    int pieces = 1;
    if (swing > m_p.focalTolerance && theta > 0) {
      const double perPiece = 2 * std::acos(1 - m_p.focalTolerance / swing);
      pieces = std::clamp(static_cast<int>(std::ceil(theta / perPiece)), 1, 64);
    }
    const Eigen::Vector3d fa = a.pose.T_B_E * pL, fb = b.pose.T_B_E * pL;
    Pose from = a.pose.T_B_E;
    Joints q = start;
    for (int k = 1; k <= pieces; ++k) {
      Pose to = b.pose.T_B_E;
      if (k < pieces) {
        const double t = static_cast<double>(k) / pieces;
        const Eigen::Matrix3d R = ra.slerp(t, rb).toRotationMatrix();
        to = makePose(R, fa + t * (fb - fa) - R * pL);
      }
      auto reached =
          line(from, to, q, m_p.toolSpeed, region, k == pieces ? std::optional(index) : std::nullopt,
               pieces == 1 ? what : what + " (piece " + std::to_string(k) + " of " + std::to_string(pieces) + ")");
      if (!reached) return reached;
      q = *reached;
      from = to;
    }
    if (pieces > 1) ++m_out.split;
    return q;
  }

  /// A straight move back out along the shot's normal (closer distances, then directions turned towards
  /// the shoulder, tried when the full one fails).
  Expected<void> backOut(const PlannedShot& shot, const Joints& q, std::size_t region, const std::string& what) {
    std::optional<Error> first;
    for (const Eigen::Vector3d& direction : retreatDirections(shot, m_p.line.dh)) {
      for (const double d : backOffDistances()) {
        auto out = line(shot.pose.T_B_E, backedOff(shot, d, direction), q, m_p.toolSpeed, region, std::nullopt, what);
        if (out) return {};
        if (!first) first = out.error();
      }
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
  if (!(params.toolSpeed > 0) || !(params.toolAcceleration > 0) || !(params.approachDistance >= 0) ||
      !(params.jointSpeed > 0) || !(params.jointAcceleration > 0) || !std::isfinite(params.toolSpeed) ||
      !std::isfinite(params.approachDistance)) {
    return makeError(ErrorCode::InvalidArgument,
                     "treatment motion: tool and joint speeds and accelerations must be positive, the approach "
                     "distance >= 0");
  }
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
