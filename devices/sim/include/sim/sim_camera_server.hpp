#pragma once
// The simulated RGB-D camera of the cell: a render thread (which owns the one GL context) renders the
// head at the frame rate from the camera pose T_B_C = T_B_E * T_E_C, with T_B_E from a pose provider
// (the simulated robot's TCP) and the head at T_B_H from another provider (the head may move), and
// keeps the newest frame; TCP clients (devices::SimCameraClient) fetch it with the protocol of
// docs/sim_camera_protocol.md. Threads: render, accept, one per client (at most maxClients); all stop
// and are joined by the destructor.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "devices/rgbd_camera.hpp"
#include "devices/sim_camera_protocol.hpp"
#include "pipeline/error.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/transform.hpp"
#include "sim/sim_camera_renderer.hpp"
#include "sim/sim_robot.hpp"

namespace skinlaser::sim {

/// Returns a pose when called; called from the render thread, so it must be thread-safe.
using PoseProvider = std::function<Pose()>;

/// The simulated robot's actual TCP pose T_B_E as a provider (the robot must outlive the server).
inline PoseProvider robotTcpProvider(const SimRobot& robot) {
  return [&robot] { return robot.snapshot().tcp; };
}

struct SimCameraServerParams {
  SimCameraParams camera;
  Pose T_E_C = Pose::Identity();  ///< hand-eye pose of the camera (cell config end_effector.T_E_C)
  double frameRate = 30.0;        ///< Hz; a slower machine renders as fast as it can
  std::string host = "127.0.0.1";
  std::uint16_t port = devices::simcam::kDefaultPort;  ///< 0 = any free port (see port())
  int maxClients = 4;
  std::uint64_t seed = 1;  ///< the noise seed of frame n is a hash of (seed, n)
};

class SimCameraServer {
 public:
  /// Starts the render thread (creating its headless GL context and uploading the head; errors there
  /// are returned here) and the listener. head: vertices in H, metres.
  static Expected<std::unique_ptr<SimCameraServer>> start(const TriangleMesh& head, PoseProvider T_B_E,
                                                          PoseProvider T_B_H, const SimCameraServerParams& params);
  ~SimCameraServer();
  SimCameraServer(const SimCameraServer&) = delete;
  SimCameraServer& operator=(const SimCameraServer&) = delete;

  std::uint16_t port() const;
  /// Frames rendered since start (the newest frame's sequence). The camera renders its stream only while a
  /// client is connected.
  std::uint64_t framesRendered() const;
  /// The newest frame, if any (for in-process viewers and tests; clients use TCP).
  std::optional<devices::RgbdFrame> latestFrame() const;
  /// The last render error (empty while rendering works); clients get it as an Error reply.
  std::string lastError() const;
  int connectedClients() const;

 private:
  struct Impl;
  explicit SimCameraServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::sim
