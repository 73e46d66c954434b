#include "worker/scan_task.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>

#include "devices/camera_factory.hpp"
#include "devices/rgbd_recording.hpp"
#include "devices/ur_robot.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/face_pose.hpp"
#include "pipeline/json_geometry.hpp"
#include "pipeline/scan_frontal.hpp"

namespace skinlaser::app {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

tl::unexpected<Error> fail(const std::string& step, const Error& e) {
  return makeError(e.code, "scan: " + step + ": " + e.message);
}

std::string format(const char* fmt, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

/// One capture: the frame and the robot's measured flange pose while the camera saw it.
struct Capture {
  devices::RgbdFrame frame;
  Pose T_B_E = Pose::Identity();
  std::optional<Pose> T_B_C_camera;  ///< what the camera backend reported (the simulator knows it)
};

class ScanRun {
 public:
  ScanRun(const ScanTaskParams& params, const ProgressSink& progress, const std::atomic<bool>& cancel)
      : m_params(params), m_config(params.config), m_progress(progress), m_cancel(cancel) {}

  Expected<ScanSummary> run() {
    m_summary.framesDir = m_params.outDir / "frames";
    m_summary.cloudPath = m_params.outDir / "cloud.ply";
    m_summary.scanJsonPath = m_params.outDir / "scan.json";
    auto recorder = devices::RgbdRecorder::create(m_summary.framesDir);
    if (!recorder) return fail("output", recorder.error());
    auto landmarker = FaceLandmarker::create(m_params.landmarker);
    if (!landmarker) return fail("face model", landmarker.error());
    if (auto r = connect(); !r) return tl::unexpected(r.error());
    auto scanned = scanAndReturn(*recorder, *landmarker);
    // The program ends whatever happened (the robot stops with it).
    if (auto s = m_robot->stopControl(); !s && scanned) return fail("robot", s.error());
    if (!scanned) return tl::unexpected(scanned.error());
    if (auto r = reconstruct(*landmarker); !r) return tl::unexpected(r.error());
    return m_summary;
  }

 private:
  void say(const std::string& line) const {
    if (m_progress) m_progress(line);
  }

  Expected<void> connect() {
    devices::UrRobotParams robotParams = devices::urRobotParams(m_config, m_config.sim.portOffset);
    // No laser fires during a scan: a moment's stall of the state stream on a busy host must not abort it
    // (the treatment keeps the safety configuration's limit).
    robotParams.maxStateAge = std::max(robotParams.maxStateAge, std::chrono::milliseconds(100));
    auto robot = devices::UrRobot::connect(robotParams);
    if (!robot) return fail("robot", robot.error());
    m_robot = std::move(*robot);
    auto camera = devices::openCamera(m_config);
    if (!camera) return fail("camera", camera.error());
    m_camera = std::move(*camera);
    say(format("connected: robot %s:%d (RTDE %.0f Hz), camera %s", robotParams.host.c_str(), robotParams.ports.rtde,
               m_robot->stateFrequency(), m_camera->description().c_str()));
    if (auto r = m_robot->powerOn(); !r) return fail("robot", r.error());
    if (auto r = m_robot->startControl(); !r) return fail("robot", r.error());
    say("control program running; " + m_robot->scheduling());
    return {};
  }

  /// A joint move that can be cancelled while it runs.
  Expected<void> moveTo(const Joints& q, const std::string& what) {
    const auto start = Clock::now();
    if (auto r = m_robot->moveJ(q, m_config.scan.jointSpeed, m_config.scan.jointAcceleration, true); !r)
      return fail("move to " + what, r.error());
    for (;;) {
      auto done = m_robot->waitForMotion(std::chrono::milliseconds(100));
      if (done) break;
      if (done.error().code != ErrorCode::Timeout) return fail("move to " + what, done.error());
      if (m_cancel.load()) {
        (void)m_robot->stopL();
        return cancelled();
      }
      if (secondsSince(start) > 120) return fail("move to " + what, {ErrorCode::Timeout, "not done in 120 s"});
    }
    m_summary.motionSeconds += secondsSince(start);
    return {};
  }

  tl::unexpected<Error> cancelled() const { return makeError(ErrorCode::Cancelled, "scan: cancelled by the operator"); }

  /// Drops the frames that may have been exposed while the arm moved, then takes the next one with the
  /// robot's pose (the arm stands still, so the state now is the state at the exposure).
  Expected<Capture> capture(const std::string& what) {
    const auto start = Clock::now();
    const auto timeout = std::chrono::milliseconds(3000);
    for (int i = 0; i < m_params.settleFrames; ++i) {
      if (auto f = m_camera->grab(timeout); !f) return fail("camera at " + what, f.error());
    }
    auto frame = m_camera->grab(timeout);
    if (!frame) return fail("camera at " + what, frame.error());
    const devices::UrRobotState state = m_robot->state();
    if (state.stale) return fail("robot at " + what, {ErrorCode::Timeout, "stale state: " + state.staleReason});
    const double speed = Eigen::Map<const Eigen::Vector3d>(state.tcpSpeed.data()).norm();
    if (speed > 1e-3)
      return fail("robot at " + what, {ErrorCode::DeviceFault, format("still moving at %.1f mm/s", speed * 1e3)});
    m_summary.motionSeconds += secondsSince(start);
    Capture c;
    c.T_B_C_camera = frame->T_B_C;
    c.frame = std::move(*frame);
    c.T_B_E = state.T_B_E;
    c.frame.T_B_C = c.T_B_E * m_config.endEffector.T_E_C;  // the robot's idea, which the reconstruction uses
    return c;
  }

  Expected<void> scanAndReturn(devices::RgbdRecorder& recorder, const FaceLandmarker& landmarker) {
    const Joints start = m_config.scan.startJoints;
    say(format("moving to the scan's start pose (scan.start_joints_rad)"));
    if (auto r = moveTo(start, "the start pose"); !r) return r;
    auto first = capture("the start pose");
    if (!first) return tl::unexpected(first.error());

    // The face and its pose (eqs. 1-2) from the start view.
    auto computeStart = Clock::now();
    auto face = landmarker.detectPrimary(first->frame.color);
    if (!face) return fail("start view", face.error());
    auto pose = estimateFacePose(face->face.landmarks, first->frame.depth, first->frame.K);
    if (!pose) return fail("start view: face pose", pose.error());
    m_T_B_F = faceInBase(first->T_B_E, m_config.endEffector.T_E_C, pose->T_C_F);
    ViewpointParams vp;
    vp.count = m_config.scan.viewpoints;
    vp.angle = m_config.scan.angle;
    vp.distance = m_config.scan.distance;
    vp.T_E_C = m_config.endEffector.T_E_C;
    vp.seed = m_robot->state().q;
    auto plan = planViewpoints(m_T_B_F, vp);
    if (!plan) return fail("viewpoints", plan.error());
    m_plan = *plan;
    m_summary.computeSeconds += secondsSince(computeStart);
    const Eigen::Vector3d eyes = pose->leftEye - pose->rightEye;
    say(
        format("face found (%zu in view), eyes %.1f mm apart, %.0f mm from the camera; %zu viewpoints planned, "
               "%zu skipped",
               face->facesFound, eyes.norm() * 1e3, pose->T_C_F.translation().z() * 1e3, m_plan.visit.size(),
               m_plan.skipped.size()));
    for (const Viewpoint& v : m_plan.skipped) {
      const std::string w =
          format("viewpoint %s %+.0f deg skipped: %s", toString(v.kind), v.angle / kDeg, v.unreachable.c_str());
      say(w);
      m_summary.warnings.push_back(w);
    }
    m_summary.skipped = m_plan.skipped.size();

    for (std::size_t i = 0; i < m_plan.visit.size(); ++i) {
      if (m_cancel.load()) return cancelled();
      const Viewpoint& v = m_plan.visit[i];
      const std::string name =
          format("viewpoint %zu/%zu (%s %+.0f deg)", i + 1, m_plan.visit.size(), toString(v.kind), v.angle / kDeg);
      const auto moveStart = Clock::now();
      if (auto r = moveTo(*v.joints, name); !r) return r;
      auto c = capture(name);
      if (!c) return tl::unexpected(c.error());
      if (auto w = recorder.write(c->frame); !w) return fail("recording", w.error());
      const Pose reached = v.T_B_E.inverse() * c->T_B_E;
      say(format("%s: captured frame %llu after %.1f s, flange %.2f mm / %.2f deg from the viewpoint", name.c_str(),
                 static_cast<unsigned long long>(c->frame.sequence), secondsSince(moveStart),
                 reached.translation().norm() * 1e3, Eigen::AngleAxisd(reached.linear()).angle() / kDeg));
      m_captures.push_back(std::move(*c));
    }
    say("returning to the start pose");
    return moveTo(start, "the start pose");
  }

  Expected<void> reconstruct(const FaceLandmarker& landmarker) {
    const auto start = Clock::now();
    std::vector<CapturedView> views;
    for (const Capture& c : m_captures) views.push_back({c.frame.color, c.frame.depth, c.frame.K, *c.frame.T_B_C});
    auto scan = reconstructScan(views, landmarker, m_params.reconstruction);
    if (!scan) return fail("reconstruction", scan.error());
    m_summary.registrationSeconds = scan->registerSeconds;
    json viewsJson = json::array();
    for (std::size_t i = 0; i < views.size(); ++i) {
      const Viewpoint& v = m_plan.visit[i];
      const ViewCrop& crop = scan->crops[i];
      const ViewRegistration& reg = scan->fused.views[i];
      json j = {{"frame", i},
                {"kind", toString(v.kind)},
                {"angle_deg", v.angle / kDeg},
                {"T_B_C_planned", poseToJson(v.T_B_C)},
                {"T_B_C", poseToJson(views[i].T_B_C)},
                {"crop", {crop.crop.left, crop.crop.top, crop.crop.right, crop.crop.bottom}},
                {"face_detected", crop.faceDetected},
                {"points", crop.points},
                {"registration",
                 {{"correction", poseToJson(reg.correction)},
                  {"geometric_fitness", reg.geometric.fitness},
                  {"colored_fitness", reg.colored.fitness},
                  {"colored_rmse_m", reg.colored.rmse},
                  {"kept", reg.kept}}}};
      if (m_captures[i].T_B_C_camera) j["T_B_C_reported_by_camera"] = poseToJson(*m_captures[i].T_B_C_camera);
      viewsJson.push_back(j);
      if (!crop.note.empty()) m_summary.warnings.push_back(format("view %zu: %s", i + 1, crop.note.c_str()));
      if (!reg.kept.empty()) m_summary.warnings.push_back(format("view %zu: %s", i + 1, reg.kept.c_str()));
      say(describeView(*scan, i));
    }
    json skipped = json::array();
    for (const Viewpoint& v : m_plan.skipped)
      skipped.push_back({{"kind", toString(v.kind)}, {"angle_deg", v.angle / kDeg}, {"reason", v.unreachable}});
    const json root = {{"format", "skinlaser-scan"},
                       {"version", 1},
                       {"cloud", "cloud.ply"},
                       {"frames", "frames"},
                       {"T_B_F", poseToJson(m_T_B_F)},
                       {"viewpoints", viewsJson},
                       {"skipped", skipped},
                       {"scan",
                        {{"viewpoints", m_config.scan.viewpoints},
                         {"angle_deg", m_config.scan.angle / kDeg},
                         {"distance_m", m_config.scan.distance}}}};
    if (auto w = writeFileAtomic(m_summary.scanJsonPath.string(), root.dump(1) + "\n"); !w)
      return fail("output", w.error());
    ScanFrontal frontal;
    frontal.intrinsics = views.front().K;
    frontal.T_B_C = views.front().T_B_C;
    frontal.landmarks = scan->frontalFace.landmarks;
    if (auto w = writeScanFrontal(m_params.outDir.string(), frontal); !w) return fail("output", w.error());
    if (auto w = writeCloud(m_summary.cloudPath.string(), scan->fused.cloud); !w) return fail("output", w.error());
    m_summary.views = views.size();
    m_summary.points = scan->fused.cloud.size();
    m_summary.computeSeconds += secondsSince(start);
    return {};
  }

  const ScanTaskParams& m_params;
  const CellConfig& m_config;
  const ProgressSink& m_progress;
  const std::atomic<bool>& m_cancel;
  std::unique_ptr<devices::UrRobot> m_robot;
  std::unique_ptr<devices::RgbdCamera> m_camera;
  Pose m_T_B_F = Pose::Identity();
  ViewpointPlan m_plan;
  std::vector<Capture> m_captures;
  ScanSummary m_summary;
};

}  // namespace

std::filesystem::path newScanFolder(const std::filesystem::path& work) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char name[64];
  std::strftime(name, sizeof name, "scan-%Y%m%d-%H%M%S", &local);
  std::filesystem::path dir = work / name;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = work / (std::string(name) + "-" + std::to_string(k));
  return dir;
}

Expected<ScanSummary> runScan(const ScanTaskParams& params, const ProgressSink& progress,
                              const std::atomic<bool>& cancel) {
  ScanRun run(params, progress, cancel);
  return run.run();
}

}  // namespace skinlaser::app
