#pragma once
// Client of the laser's remote-control port (docs/laser_protocol.md): sets the pulse parameters and
// reads the laser's status. One request at a time (thread-safe, serialised); every request has a
// timeout; a broken connection is reopened on the next request.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "devices/laser_protocol.hpp"
#include "devices/tcp_socket.hpp"

namespace skinlaser::devices {

struct LaserControlEndpoint {
  std::string host = "127.0.0.1";
  std::uint16_t port = kDefaultLaserControlPort;
  std::chrono::milliseconds timeout{500};
};

class LaserControlClient {
 public:
  explicit LaserControlClient(LaserControlEndpoint endpoint) : m_endpoint(std::move(endpoint)) {}

  /// Sends SET <key> <value>; the laser's ERR reply becomes an InvalidArgument error with its text.
  Expected<void> set(LaserParamKey key, double value);
  /// Sets energy, spot and rate, then reads the status back and checks the laser holds exactly them.
  Expected<void> setParams(const LaserParams& params);
  Expected<LaserStatusReport> status();
  /// Forces the laser into STANDBY from the control port (independent of the arm line).
  Expected<void> standby();
  bool connected() const;

 private:
  Expected<std::string> request(const std::string& line);
  LaserControlEndpoint m_endpoint;
  mutable std::mutex m_mutex;
  TcpSocket m_socket;
};

}  // namespace skinlaser::devices
