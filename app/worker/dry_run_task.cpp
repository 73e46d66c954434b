#include "worker/dry_run_task.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <memory>

#include "devices/ur_robot.hpp"
#include "pipeline/ur5_kinematics.hpp"

namespace skinlaser::app {

namespace {

using Clock = std::chrono::steady_clock;

std::string format(const char* fmt, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

tl::unexpected<Error> fail(const std::string& step, const Error& e) {
  return makeError(e.code, "dry run: " + step + ": " + e.message);
}

class DryRun {
 public:
  DryRun(const DryRunParams& params, const std::function<void(const std::string&)>& line, DryRunProgress& progress,
         const std::atomic<bool>& cancel)
      : m_params(params), m_line(line), m_progress(progress), m_cancel(cancel) {}

  Expected<DryRunSummary> run(const ShotPlan& plan) {
    const auto start = Clock::now();
    std::size_t total = 0;
    for (const RegionPlan& r : plan.regions) {
      for (const PlannedShot& s : r.shots) (s.joints ? total : m_summary.skippedUnreachable) += 1;
    }
    if (total == 0) return makeError(ErrorCode::InvalidArgument, "dry run: the plan has no reachable shot");
    m_progress.visited = 0;
    m_progress.total = total;
    const auto robotParams = devices::urRobotParams(m_params.config, m_params.config.sim.portOffset);
    auto robot = devices::UrRobot::connect(robotParams);
    if (!robot) return fail("robot", robot.error());
    m_robot = std::move(*robot);
    say(format("connected: robot %s:%d; the laser stays disarmed", robotParams.host.c_str(), robotParams.ports.rtde));
    if (auto r = m_robot->powerOn(); !r) return fail("robot", r.error());
    if (auto r = m_robot->startControl(); !r) return fail("robot", r.error());
    auto visited = visitAll(plan);
    if (!visited) (void)m_robot->stopL();
    // The program ends whatever happened.
    if (auto s = m_robot->stopControl(); !s && visited) return fail("robot", s.error());
    if (!visited) return tl::unexpected(visited.error());
    m_summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    say(format("dry run done: %zu shots visited, flange within %.2f mm of the plan, %.1f s", m_summary.visited,
               1e3 * m_summary.maxPositionError, m_summary.seconds));
    return m_summary;
  }

 private:
  void say(const std::string& text) const {
    if (m_line) m_line(text);
  }

  tl::unexpected<Error> cancelled() const {
    return makeError(ErrorCode::Cancelled, "dry run: stopped by the operator");
  }

  /// Waits for the asynchronous move just sent, polling the operator's STOP.
  Expected<void> finish(const std::string& what) {
    const auto start = Clock::now();
    for (;;) {
      auto done = m_robot->waitForMotion(std::chrono::milliseconds(50));
      if (done) return {};
      if (done.error().code != ErrorCode::Timeout) return fail(what, done.error());
      if (m_cancel.load()) return cancelled();
      if (Clock::now() - start > std::chrono::seconds(120))
        return fail(what, {ErrorCode::Timeout, "not done in 120 s"});
    }
  }

  Expected<void> jointMove(const Joints& q, const std::string& what) {
    if (m_cancel.load()) return cancelled();
    if (auto r = m_robot->moveJ(q, m_params.config.scan.jointSpeed, m_params.config.scan.jointAcceleration, true); !r)
      return fail(what, r.error());
    return finish(what);
  }

  Expected<void> linearMove(const Pose& T_B_E, const std::string& what) {
    if (m_cancel.load()) return cancelled();
    if (auto r = m_robot->moveL(T_B_E, m_params.toolSpeed, m_params.toolAcceleration, true); !r)
      return fail(what, r.error());
    return finish(what);
  }

  /// The flange pose backed off from the shot along the skin's outward normal.
  static Pose backedOff(const PlannedShot& shot, double distance) {
    Pose T = shot.pose.T_B_E;
    T.translation() += distance * shot.normal;
    return T;
  }

  Expected<void> visitAll(const ShotPlan& plan) {
    for (const RegionPlan& region : plan.regions) {
      std::vector<const PlannedShot*> shots;
      for (const PlannedShot& s : region.shots)
        if (s.joints) shots.push_back(&s);
      if (shots.empty()) continue;
      const std::string name = region.name;
      const Pose approach = backedOff(*shots.front(), m_params.approachDistance);
      auto q = findReachable(approach, *shots.front()->joints);
      if (!q) return fail(name + ": approach pose", q.error());
      say(format("%s: approaching the first of %zu shots", name.c_str(), shots.size()));
      if (auto r = jointMove(*q, name + ": approach"); !r) return r;
      for (std::size_t i = 0; i < shots.size(); ++i) {
        if (auto r = linearMove(shots[i]->pose.T_B_E, format("%s: shot %zu", name.c_str(), i + 1)); !r) return r;
        const devices::UrRobotState state = m_robot->state();
        const double error = (state.T_B_E.translation() - shots[i]->pose.T_B_E.translation()).norm();
        m_summary.maxPositionError = std::max(m_summary.maxPositionError, error);
        ++m_summary.visited;
        m_progress.visited = m_summary.visited;
        if (i + 1 == shots.size() || (i + 1) % 25 == 0)
          say(format("%s: shot %zu/%zu reached (no pulse)", name.c_str(), i + 1, shots.size()));
      }
      if (auto r = linearMove(backedOff(*shots.back(), m_params.approachDistance), name + ": retract"); !r) return r;
    }
    say("back to the start pose");
    return jointMove(m_params.config.scan.startJoints, "return to the start pose");
  }

  const DryRunParams& m_params;
  const std::function<void(const std::string&)>& m_line;
  DryRunProgress& m_progress;
  const std::atomic<bool>& m_cancel;
  std::unique_ptr<devices::UrRobot> m_robot;
  DryRunSummary m_summary;
};

}  // namespace

Expected<DryRunSummary> runDryRun(const ShotPlan& plan, const DryRunParams& params,
                                  const std::function<void(const std::string&)>& progressLine, DryRunProgress& progress,
                                  const std::atomic<bool>& cancel) {
  if (!(params.toolSpeed > 0) || !(params.toolAcceleration > 0) || !(params.approachDistance >= 0))
    return makeError(ErrorCode::InvalidArgument, "dry run: tool speed and acceleration must be positive");
  DryRun run(params, progressLine, progress, cancel);
  return run.run(plan);
}

}  // namespace skinlaser::app
