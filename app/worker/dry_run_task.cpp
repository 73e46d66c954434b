#include "worker/dry_run_task.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <memory>

#include "devices/ur_robot.hpp"
#include "pipeline/treatment_motion.hpp"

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
    for (const RegionPlan& r : plan.regions)
      for (const PlannedShot& s : r.shots)
        if (!s.joints) ++m_summary.skippedUnreachable;
    // Every move is planned and checked before the robot moves at all.
    auto motion = planTreatmentMotion(plan, m_params.config.scan.startJoints, m_params.motion);
    if (!motion) return makeError(motion.error().code, "dry run: " + motion.error().message);
    m_summary.hops = motion->hops;
    m_summary.slowed = motion->slowed;
    m_progress.visited = 0;
    m_progress.total = motion->shots;
    const auto robotParams = devices::urRobotParams(m_params.config, m_params.config.sim.portOffset);
    auto robot = devices::UrRobot::connect(robotParams);
    if (!robot) return fail("robot", robot.error());
    m_robot = std::move(*robot);
    say(format("connected: robot %s:%d; the laser stays disarmed", robotParams.host.c_str(), robotParams.ports.rtde));
    say(format(
        "%zu moves checked: %zu shots, %zu slowed for the wrist (slowest %.1f mm/s), %zu split to keep the "
        "focus on the chord, %zu hops",
        motion->steps.size(), motion->shots, motion->slowed, 1e3 * motion->slowestSpeed, motion->split, motion->hops));
    if (auto r = m_robot->powerOn(); !r) return fail("robot", r.error());
    if (auto r = m_robot->startControl(); !r) return fail("robot", r.error());
    say("control program running; " + m_robot->scheduling());
    auto visited = visitAll(plan, *motion);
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

  Expected<void> send(const MotionStep& step) {
    if (m_cancel.load()) return cancelled();
    auto r = step.kind == MotionStep::Kind::Joint ? m_robot->moveJ(step.q, step.speed, step.acceleration, true)
                                                  : m_robot->moveL(step.T_B_E, step.speed, step.acceleration, true);
    if (!r) return fail(step.what, r.error());
    return finish(step.what);
  }

  Expected<void> visitAll(const ShotPlan& plan, const TreatmentMotion& motion) {
    std::size_t region = plan.regions.size();
    std::size_t inRegion = 0, regionTotal = 0;
    for (const MotionStep& step : motion.steps) {
      if (step.region != region && step.region < plan.regions.size()) {
        region = step.region;
        inRegion = 0;
        regionTotal = 0;
        for (const PlannedShot& s : plan.regions[region].shots) regionTotal += s.joints ? 1 : 0;
        say(format("%s: approaching the first of %zu shots", plan.regions[region].name.c_str(), regionTotal));
      } else if (step.region == plan.regions.size() && region != step.region) {
        region = step.region;
        say("back to the start pose");
      }
      if (auto r = send(step); !r) return r;
      if (!step.shot) continue;
      const PlannedShot& shot = plan.regions[step.region].shots[*step.shot];
      const devices::UrRobotState state = m_robot->state();
      const double error = (state.T_B_E.translation() - shot.pose.T_B_E.translation()).norm();
      m_summary.maxPositionError = std::max(m_summary.maxPositionError, error);
      ++m_summary.visited;
      ++inRegion;
      m_progress.visited = m_summary.visited;
      if (inRegion == regionTotal || inRegion % 25 == 0)
        say(format("%s: shot %zu/%zu reached (no pulse)", plan.regions[step.region].name.c_str(), inRegion,
                   regionTotal));
    }
    return {};
  }

  const DryRunParams& m_params;
  const std::function<void(const std::string&)>& m_line;
  DryRunProgress& m_progress;
  const std::atomic<bool>& m_cancel;
  std::unique_ptr<devices::UrRobot> m_robot;
  DryRunSummary m_summary;
};

}  // namespace

DryRunParams dryRunParams(const CellConfig& config) {
  DryRunParams p;
  p.config = config;
  p.motion.jointSpeed = config.scan.jointSpeed;
  p.motion.jointAcceleration = config.scan.jointAcceleration;
  p.motion.T_E_L = config.endEffector.T_E_L;
  return p;
}

Expected<DryRunSummary> runDryRun(const ShotPlan& plan, const DryRunParams& params,
                                  const std::function<void(const std::string&)>& progressLine, DryRunProgress& progress,
                                  const std::atomic<bool>& cancel) {
  if (auto valid = validateMotionParams(params.motion); !valid)
    return makeError(ErrorCode::InvalidArgument, "dry run: " + valid.error().message);
  DryRun run(params, progressLine, progress, cancel);
  return run.run(plan);
}

}  // namespace skinlaser::app
