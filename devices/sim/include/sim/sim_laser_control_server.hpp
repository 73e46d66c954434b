#pragma once
// The simulated laser's remote-control port (docs/laser_protocol.md): a TCP server answering one line
// per request line. Each client has its own thread; all threads stop and are joined in the destructor.
#include <cstdint>
#include <memory>
#include <string>

#include "devices/tcp_socket.hpp"
#include "sim/sim_laser.hpp"
#include "sim/thread_per_client_server.hpp"

namespace skinlaser::sim {

class SimLaserControlServer {
 public:
  /// Listens on host:port (port 0 picks a free one, see port()).
  static Expected<std::unique_ptr<SimLaserControlServer>> start(SimLaser& laser, const std::string& host,
                                                                std::uint16_t port);
  ~SimLaserControlServer();
  SimLaserControlServer(const SimLaserControlServer&) = delete;
  SimLaserControlServer& operator=(const SimLaserControlServer&) = delete;

  std::uint16_t port() const { return m_clients.port(); }
  /// The reply the laser gives to one request line (also used by the tests without a socket).
  static std::string handle(SimLaser& laser, const std::string& line);

 private:
  SimLaserControlServer(SimLaser& laser, devices::TcpListener listener);
  void serve(devices::TcpSocket socket);

  SimLaser& m_laser;
  ThreadPerClientServer m_clients;
};

}  // namespace skinlaser::sim
