#pragma once
// The whole simulated treatment cell behind `skinlaser sim`: the UR controller (RTDE, primary,
// secondary, dashboard servers around a SimRobot stepped at the control rate), the RGB-D camera
// server, the laser (wired to the robot's tool outputs, with its remote-control port), three TOF
// sensors on pseudo-terminals, and the head with its tracker stream. Everything listens on loopback
// at the real UR ports (or the project's own for the other devices) shifted by a port offset.
#include <array>
#include <memory>
#include <optional>
#include <string>

#include "devices/laser_protocol.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/error.hpp"
#include "pipeline/mesh.hpp"
#include "sim/sim_head.hpp"

namespace skinlaser::sim {

/// Default ports of the devices that are not in the cell configuration (UR's and the laser's
/// remote-control port are: robot.ports, laser.control_port).
struct SimDevicePorts {
  int tracker = 30020;
  int camera = 30100;
};

struct SimCellParams {
  CellConfig config = defaultCellConfig();
  std::string host = "127.0.0.1";
  int portOffset = 0;
  SimDevicePorts devicePorts;
  /// Head mesh in its head frame H (origin between the eyes, x to the patient's left, y up, z out of
  /// the face, metres): "builtin" or a file, optionally scaled and shifted into that frame.
  std::string headMesh = "builtin";
  MeshLoadOptions headLoad;
  double headScale = 1.0;
  Eigen::Vector3d headOffset = Eigen::Vector3d::Zero();  ///< added after scaling, m
  std::optional<HeadDrift> headDrift;                    ///< none: the head keeps still
  bool cb3 = false;                                      ///< CB3 controller (125 Hz) instead of e-Series
  bool robotPoweredOn = false;                           ///< skip the power-on / brake-release sequence
  std::string truthDir;                                  ///< ground truth written here ("" = none)
};

class SimCell {
 public:
  static Expected<std::unique_ptr<SimCell>> start(const SimCellParams& params);
  ~SimCell();
  SimCell(const SimCell&) = delete;
  SimCell& operator=(const SimCell&) = delete;

  /// "ready dashboard=P primary=P secondary=P rtde=P camera=P laser=P tracker=P tof=/dev/pts/a,b,c"
  std::string readyLine() const;
  /// The three TOF sensors' serial devices (pseudo-terminals), for a client in the same process.
  std::array<std::string, 3> tofDevices() const;
  /// What the controller's real-time threads run under (config robot.realtime_priority):
  /// "SCHED_FIFO 80", or "normal (SCHED_FIFO 80 refused: ...)".
  const std::string& scheduling() const;
  /// Stops every server and thread; writes the pulse log into truthDir. Idempotent.
  void stop();

 private:
  struct Impl;
  explicit SimCell(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::sim
