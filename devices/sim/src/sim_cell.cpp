#include "sim/sim_cell.hpp"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "pipeline/assets.hpp"
#include "pipeline/ur_pose.hpp"
#include "sim/dashboard_server.hpp"
#include "sim/mesh_raycaster.hpp"
#include "sim/primary_server.hpp"
#include "sim/rtde_server.hpp"
#include "sim/script_host.hpp"
#include "sim/sim_camera_server.hpp"
#include "sim/sim_head_tracker.hpp"
#include "sim/sim_laser.hpp"
#include "sim/sim_laser_control_server.hpp"
#include "sim/sim_robot.hpp"
#include "sim/sim_tof.hpp"

namespace skinlaser::sim {

struct SimCell::Impl {
  SimCellParams params;
  TriangleMesh head;
  std::unique_ptr<SimRobot> robot;
  std::unique_ptr<ScriptHost> scripts;
  std::unique_ptr<SimLaser> laser;
  SimHead headMotion;
  std::chrono::steady_clock::time_point startTime = std::chrono::steady_clock::now();
  std::unique_ptr<RtdeServer> rtde;
  std::unique_ptr<PrimaryServer> primary, secondary;
  std::unique_ptr<DashboardServer> dashboard;
  std::unique_ptr<SimCameraServer> camera;
  std::unique_ptr<SimLaserControlServer> laserControl;
  std::unique_ptr<SimTof> tof;
  std::unique_ptr<SimHeadTracker> tracker;
  std::atomic<bool> stopControl{false};
  std::thread control;
  std::string scheduling;  ///< of the control loop
  bool stopped = false;

  Pose headPose() const {
    return headMotion.pose(std::chrono::duration<double>(std::chrono::steady_clock::now() - startTime).count());
  }

  /// The controller's real-time loop: one robot step and one laser cycle per period, on absolute
  /// deadlines so the rate does not drift.
  void controlLoop(std::promise<std::string> schedulingOut) {
    schedulingOut.set_value(robot->enterRealtime());
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(robot->controlPeriod()));
    auto next = std::chrono::steady_clock::now();
    while (!stopControl.load()) {
      const bool catchingUp = std::chrono::steady_clock::now() > next + 2 * period;
      robot->step(catchingUp);
      laser->onCycle(robot->snapshot());
      next += period;
      const auto now = std::chrono::steady_clock::now();
      if (next < now - 50 * period) next = now;  // far behind (machine stalled): resynchronise
      std::this_thread::sleep_until(next);
    }
  }

  std::uint16_t port(int base) const { return static_cast<std::uint16_t>(base + params.portOffset); }

  void writeTruth() const {
    if (params.truthDir.empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(params.truthDir, ec);
    nlohmann::json j;
    const Pose T_B_H = headPose();
    const UrPose p = toUrPose(T_B_H);
    j["T_B_H"] = {p.v[0], p.v[1], p.v[2], p.v[3], p.v[4], p.v[5]};
    j["T_B_H_matrix"] = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) j["T_B_H_matrix"].push_back(T_B_H.matrix()(r, c));
    j["head_mesh"] = params.headMesh == "builtin" ? builtinHeadPath() : params.headMesh;
    j["head_scale"] = params.headScale;
    j["head_offset"] = {params.headOffset.x(), params.headOffset.y(), params.headOffset.z()};
    std::ofstream(params.truthDir + "/head.json") << j.dump(1) << "\n";
    (void)laser->exportPulseLog(params.truthDir + "/pulses.jsonl");
  }
};

SimCell::SimCell(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
SimCell::~SimCell() {
  stop();
}

Expected<std::unique_ptr<SimCell>> SimCell::start(const SimCellParams& params) {
  if (auto v = validate(params.config); !v) return tl::unexpected(v.error());
  if (params.portOffset < 0 || params.portOffset > 30000)
    return makeError(ErrorCode::InvalidArgument, "port offset must be in [0, 30000]");
  auto impl = std::make_unique<Impl>();
  impl->params = params;
  const CellConfig& cfg = params.config;

  const std::string meshPath = params.headMesh == "builtin" ? builtinHeadPath() : params.headMesh;
  auto mesh = loadMesh(meshPath, params.headLoad);
  if (!mesh) return tl::unexpected(mesh.error());
  transformMesh(*mesh, params.headScale, Eigen::Matrix3d::Identity(), params.headOffset);
  impl->head = std::move(*mesh);
  impl->headMotion.setInitialPose(cfg.sim.T_B_H);
  impl->headMotion.setDrift(params.headDrift);

  SimRobotParams robotParams;
  robotParams.controlRate = params.cb3 ? 125.0 : 500.0;
  robotParams.startPoweredOn = params.robotPoweredOn;
  robotParams.realtimePriority = cfg.robot.realtimePriority;  // one machine runs the host and its controller
  impl->robot = std::make_unique<SimRobot>(robotParams);
  ControllerInfo info;
  if (params.cb3) {
    info.major = 3;
    info.minor = 15;
    info.bugfix = 7;
    info.build = 106331;
  }
  impl->scripts = std::make_unique<ScriptHost>(*impl->robot, info);
  impl->robot->setEventSink(impl->scripts->messages().eventSink());
  SimLaserParams laserParams;
  laserParams.limits = cfg.laser.limits;
  laserParams.initial = cfg.laser.defaults;
  laserParams.T_E_L = cfg.endEffector.T_E_L;
  impl->laser = std::make_unique<SimLaser>(*impl->robot, laserParams);

  Impl* cell = impl.get();
  const std::string& host = params.host;
  RtdeServerParams rtdeParams;
  rtdeParams.controller = info;
  auto rtde = RtdeServer::start(host, impl->port(cfg.robot.ports.rtde), *impl->robot, rtdeParams);
  if (!rtde) return tl::unexpected(rtde.error());
  impl->rtde = std::move(*rtde);
  auto primary = PrimaryServer::start(host, impl->port(cfg.robot.ports.primary), *impl->robot, *impl->scripts, false);
  if (!primary) return tl::unexpected(primary.error());
  impl->primary = std::move(*primary);
  auto secondary =
      PrimaryServer::start(host, impl->port(cfg.robot.ports.secondary), *impl->robot, *impl->scripts, true);
  if (!secondary) return tl::unexpected(secondary.error());
  impl->secondary = std::move(*secondary);
  auto dashboard = DashboardServer::start(host, impl->port(cfg.robot.ports.dashboard), *impl->robot, *impl->scripts);
  if (!dashboard) return tl::unexpected(dashboard.error());
  impl->dashboard = std::move(*dashboard);

  SimCameraServerParams camParams;
  camParams.camera.intrinsics = cfg.camera.intrinsics;
  camParams.camera.depth.minDepth = cfg.camera.depthMin;
  camParams.camera.depth.maxDepth = cfg.camera.depthMax;
  // The treatment room is lit diffusely (a ring light over the chair): the skin's colour does not change
  // with the camera's viewpoint, as colored ICP assumes (the renderer's headlight shading would change it).
  camParams.camera.ambient = 1.0f;
  camParams.T_E_C = cfg.endEffector.T_E_C;
  camParams.frameRate = cfg.camera.frameRate;
  camParams.host = host;
  camParams.port = impl->port(params.devicePorts.camera);
  auto camera = SimCameraServer::start(
      impl->head, robotTcpProvider(*impl->robot), [cell] { return cell->headPose(); }, camParams);
  if (!camera) return tl::unexpected(camera.error());
  impl->camera = std::move(*camera);

  auto laserControl = SimLaserControlServer::start(*impl->laser, host, impl->port(params.config.laser.controlPort));
  if (!laserControl) return tl::unexpected(laserControl.error());
  impl->laserControl = std::move(*laserControl);

  SimTofParams tofParams;
  tofParams.sensors = cfg.endEffector.tof;
  auto raycaster = std::make_shared<const MeshRaycaster>(impl->head);
  auto tof = SimTof::start(
      raycaster, [cell] { return cell->headPose(); }, robotTcpProvider(*impl->robot), tofParams);
  if (!tof) return tl::unexpected(tof.error());
  impl->tof = std::move(*tof);

  SimHeadTrackerParams trackerParams;
  trackerParams.host = host;
  trackerParams.port = impl->port(params.devicePorts.tracker);
  auto tracker = SimHeadTracker::start([cell] { return cell->headPose(); }, trackerParams);
  if (!tracker) return tl::unexpected(tracker.error());
  impl->tracker = std::move(*tracker);

  std::promise<std::string> scheduling;
  std::future<std::string> scheduled = scheduling.get_future();
  impl->control = std::thread([cell, p = std::move(scheduling)]() mutable { cell->controlLoop(std::move(p)); });
  impl->scheduling = scheduled.get();
  impl->writeTruth();
  return std::unique_ptr<SimCell>(new SimCell(std::move(impl)));
}

const std::string& SimCell::scheduling() const {
  return m_impl->scheduling;
}

std::array<std::string, 3> SimCell::tofDevices() const {
  std::array<std::string, 3> out;  // none after stop()
  for (int i = 0; m_impl->tof && i < 3; ++i) out[static_cast<std::size_t>(i)] = m_impl->tof->devicePath(i);
  return out;
}

std::string SimCell::readyLine() const {
  const Impl& c = *m_impl;
  const auto& ports = c.params.config.robot.ports;
  std::string line =
      "ready dashboard=" + std::to_string(c.port(ports.dashboard)) +
      " primary=" + std::to_string(c.port(ports.primary)) + " secondary=" + std::to_string(c.port(ports.secondary)) +
      " rtde=" + std::to_string(c.port(ports.rtde)) + " camera=" + std::to_string(c.camera->port()) +
      " laser=" + std::to_string(c.laserControl->port()) + " tracker=" + std::to_string(c.tracker->port()) + " tof=";
  const std::array<std::string, 3> tof = tofDevices();
  for (std::size_t i = 0; i < 3; ++i) line += (i ? "," : "") + tof[i];
  return line;
}

void SimCell::stop() {
  if (!m_impl || m_impl->stopped) return;
  Impl& c = *m_impl;
  c.stopped = true;
  // Clients first, so nothing new arrives while the robot stops.
  if (c.rtde) c.rtde->stop();
  if (c.primary) c.primary->stop();
  if (c.secondary) c.secondary->stop();
  if (c.dashboard) c.dashboard->stop();
  c.camera.reset();
  c.laserControl.reset();
  c.tof.reset();
  c.tracker.reset();
  if (c.scripts) (void)c.scripts->stop();
  c.stopControl = true;
  if (c.control.joinable()) c.control.join();
  c.writeTruth();
}

}  // namespace skinlaser::sim
