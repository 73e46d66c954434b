#pragma once
// The simulated controller's dashboard server (29999): greets with "Connected: Universal Robots Dashboard
// Server", then answers one line per request line with the replies UR documents (URCL
// dashboard_client_implementation_g5.cpp), acting on SimRobot (power on/off, brake release, unlock
// protective stop) and the ScriptHost (play/stop/pause of the loaded program). An action the simulated
// controller refuses is answered "Failed to execute: <command> (<reason>)"; an unknown request
// "could not understand: '<request>'".
#include <cstdint>
#include <memory>
#include <string>

#include "devices/tcp_socket.hpp"
#include "pipeline/error.hpp"
#include "sim/script_host.hpp"
#include "sim/sim_robot.hpp"
#include "sim/thread_per_client_server.hpp"

namespace skinlaser::sim {

/// The reply line (without '\n') to one request; `quit` is set for "quit" (the server then closes).
std::string dashboardReply(const std::string& request, SimRobot& robot, ScriptHost& scripts, bool& quit);

class DashboardServer {
 public:
  static Expected<std::unique_ptr<DashboardServer>> start(const std::string& host, std::uint16_t port, SimRobot& robot,
                                                          ScriptHost& scripts);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  void stop();
  std::uint16_t port() const { return m_clients.port(); }

 private:
  DashboardServer(SimRobot& robot, ScriptHost& scripts);
  void serve(devices::TcpSocket socket);

  SimRobot& m_robot;
  ScriptHost& m_scripts;
  ThreadPerClientServer m_clients;
};

}  // namespace skinlaser::sim
