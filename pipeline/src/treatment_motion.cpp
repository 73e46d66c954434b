#include "pipeline/treatment_motion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace skinlaser {
namespace {

Pose backedOff(const PlannedShot& shot, double distance) {
  Pose T = shot.pose.T_B_E;
  T.translation() += distance * shot.normal;
  return T;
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

  /// Joint move to the shot's approach pose, then straight down to the shot.
  Expected<Joints> approach(const PlannedShot& shot, std::size_t region, std::size_t index, const std::string& name,
                            const std::string& what) {
    const Pose above = backedOff(shot, m_p.approachDistance);
    auto q = findReachable(above, *shot.joints, m_p.line.limits, m_p.approachMargins, m_p.line.dh);
    if (!q)
      return makeError(q.error().code,
                       name + ": approach pose of shot " + std::to_string(index + 1) + ": " + q.error().message);
    joint(*q, region, name + ": " + what);
    return line(above, shot.pose.T_B_E, *q, m_p.toolSpeed, region, index, shotName(name, index));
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
      auto next =
          line(a.pose.T_B_E, b.pose.T_B_E, *q, m_p.toolSpeed, region, reachable[k], shotName(name, reachable[k]));
      if (next) {
        const double v = m_out.steps.back().speed;
        if (v < m_p.toolSpeed * (1 - 1e-9)) ++m_out.slowed;
        m_out.slowestSpeed = std::min(m_out.slowestSpeed, v);
      } else {
        // No straight way: out along the normal, round in joint space, down again.
        m_out.steps.resize(before);
        auto out = line(a.pose.T_B_E, backedOff(a, m_p.approachDistance), *q, m_p.toolSpeed, region, std::nullopt,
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
    auto out = line(last.pose.T_B_E, backedOff(last, m_p.approachDistance), *q, m_p.toolSpeed, region, std::nullopt,
                    name + ": retract");
    if (!out) return tl::unexpected(out.error());
    return {};
  }

 private:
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
