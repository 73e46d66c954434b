#include "sim/sim_laser_control_server.hpp"

#include <chrono>

namespace skinlaser::sim {

using namespace std::chrono_literals;

Expected<std::unique_ptr<SimLaserControlServer>> SimLaserControlServer::start(SimLaser& laser, const std::string& host,
                                                                              std::uint16_t port) {
  auto listener = devices::TcpListener::listen(host, port);
  if (!listener) return makeError(listener.error().code, "laser control port: " + listener.error().message);
  return std::unique_ptr<SimLaserControlServer>(new SimLaserControlServer(laser, std::move(*listener)));
}

SimLaserControlServer::SimLaserControlServer(SimLaser& laser, devices::TcpListener listener) : m_laser(laser) {
  m_clients.start(std::move(listener), [this](devices::TcpSocket socket) { serve(std::move(socket)); },
                  {.acceptPoll = 50ms});
}

SimLaserControlServer::~SimLaserControlServer() {
  m_clients.stop();
}

std::string SimLaserControlServer::handle(SimLaser& laser, const std::string& line) {
  auto command = devices::parseCommand(line);
  if (!command) return "ERR " + command.error().message;
  if (const auto* set = std::get_if<devices::LaserSetCommand>(&*command)) {
    if (auto r = laser.setParam(set->key, set->value); !r) return "ERR " + r.error().message;
    return std::string("OK ") + devices::toString(set->key) + " " + devices::formatNumber(set->value);
  }
  if (std::holds_alternative<devices::LaserGetStatusCommand>(*command)) return devices::formatStatus(laser.status());
  laser.forceStandby("STANDBY command");
  return "OK STANDBY";
}

void SimLaserControlServer::serve(devices::TcpSocket socket) {
  while (!m_clients.stopping()) {
    auto line = socket.recvLine(50ms, 1024);
    if (!line) {
      if (line.error().code == ErrorCode::NotFound) continue;  // idle client
      return;                                                  // closed, or an over-long line
    }
    if (!socket.sendAll(handle(m_laser, *line) + "\n", 500ms)) return;
  }
}

}  // namespace skinlaser::sim
