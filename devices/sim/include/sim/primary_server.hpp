#pragma once
// The simulated controller's primary (30001) or secondary (30002) interface. Per client: the VERSION
// message on connect, then a ROBOT_STATE package (ROBOT_MODE_DATA, JOINT_DATA, CARTESIAN_INFO,
// KINEMATICS_INFO from SimRobot's snapshot) every 0.1 s of CONTROLLER time (10 Hz; no packages while the
// controller clock stands still), and on the primary interface only the controller's robot messages
// (ControllerMessages). Text a client writes (URScript programs, plain commands) goes to the ScriptHost.
// A client that does not read its stream within the send timeout is dropped, as a controller would.
#include <cstdint>
#include <memory>
#include <string>

#include "devices/tcp_socket.hpp"
#include "devices/ur_primary_protocol.hpp"
#include "pipeline/error.hpp"
#include "sim/script_host.hpp"
#include "sim/sim_robot.hpp"
#include "sim/thread_per_client_server.hpp"

namespace skinlaser::sim {

/// The ROBOT_STATE a controller would send for this snapshot and program status.
devices::ur::RobotState primaryRobotState(const RobotSnapshot& snapshot, const ProgramStatus& program);
/// The VERSION message for this controller identity.
devices::ur::RobotMessage versionMessage(const ControllerInfo& info, std::uint64_t timestampUs);

class PrimaryServer {
 public:
  /// Listens on host:port (0 picks a free port, see port()). `secondary`: no robot messages besides VERSION.
  static Expected<std::unique_ptr<PrimaryServer>> start(const std::string& host, std::uint16_t port, SimRobot& robot,
                                                        ScriptHost& scripts, bool secondary);
  ~PrimaryServer();
  PrimaryServer(const PrimaryServer&) = delete;
  PrimaryServer& operator=(const PrimaryServer&) = delete;

  /// Closes the listener and every connection; joins all threads. Idempotent.
  void stop();
  std::uint16_t port() const { return m_clients.port(); }
  std::size_t clientCount() const { return m_clients.clientCount(); }

 private:
  PrimaryServer(SimRobot& robot, ScriptHost& scripts, bool secondary);
  void serve(devices::TcpSocket socket);

  SimRobot& m_robot;
  ScriptHost& m_scripts;
  bool m_secondary;
  ThreadPerClientServer m_clients;
};

}  // namespace skinlaser::sim
