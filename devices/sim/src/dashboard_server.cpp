#include "sim/dashboard_server.hpp"

#include <cctype>

#include "devices/ur_dashboard_client.hpp"
#include "devices/ur_primary_client.hpp"

namespace skinlaser::sim {

namespace ur = devices::ur;
using devices::TcpListener;
using devices::TcpSocket;

namespace {

constexpr std::chrono::milliseconds kAcceptPoll{100};
constexpr std::chrono::milliseconds kPollSlice{50};
constexpr std::chrono::milliseconds kSendTimeout{1000};
constexpr std::size_t kMaxRequest = 4096;

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string failed(const std::string& command, const Error& error) {
  return "Failed to execute: " + command + " (" + error.message + ")";
}

std::string act(const std::string& command, const Expected<void>& result, const std::string& okReply) {
  return result ? okReply : failed(command, result.error());
}

const char* programStateWord(ProgramRunState s) {
  switch (s) {
    case ProgramRunState::Playing:
      return "PLAYING";
    case ProgramRunState::Paused:
      return "PAUSED";
    case ProgramRunState::Stopped:
      break;
  }
  return "STOPPED";
}

}  // namespace

std::string dashboardReply(const std::string& rawRequest, SimRobot& robot, ScriptHost& scripts, bool& quit) {
  const std::string request = trim(rawRequest);
  quit = false;
  const RobotSnapshot s = robot.snapshot();
  if (request == "power on") return act(request, robot.powerOn(), "Powering on");
  if (request == "power off") return act(request, scripts.powerOff(), "Powering off");
  if (request == "brake release") return act(request, robot.brakeRelease(), "Brake releasing");
  if (request == "unlock protective stop") {
    return act(request, robot.unlockProtectiveStop(), "Protective stop releasing");
  }
  if (request == "play") return act(request, scripts.play(), "Starting program");
  if (request == "stop") return act(request, scripts.stop(), "Stopped");
  if (request == "pause") return act(request, scripts.pause(), "Pausing program");
  if (request == "robotmode") {
    return std::string("Robotmode: ") + ur::toString(static_cast<ur::RobotMode>(static_cast<int>(s.robotMode)));
  }
  if (request == "safetymode" || request == "safetystatus") {
    const char* name = ur::toString(static_cast<ur::SafetyMode>(static_cast<int>(s.safetyMode)));
    return std::string(request == "safetymode" ? "Safetymode: " : "Safetystatus: ") + name;
  }
  const ProgramStatus program = scripts.status();
  if (request == "running") {
    return std::string("Program running: ") + (program.state == ProgramRunState::Playing ? "true" : "false");
  }
  if (request == "programState") {
    return std::string(programStateWord(program.state)) + " " + (program.loaded ? program.name : "<unnamed>");
  }
  if (request == "get loaded program") {
    return program.loaded ? "Loaded program: " + program.name : "No program loaded";
  }
  if (request == "close safety popup") return "closing safety popup";
  if (request == "close popup") return "closing popup";
  if (request.rfind("popup ", 0) == 0) return "showing popup";
  if (request.rfind("addToLog ", 0) == 0) return "Added log message";
  if (request == "is in remote control") return "true";
  if (request == "get robot model") return scripts.info().robotModel;
  if (request == "get serial number") return scripts.info().serialNumber;
  if (request == "version") return scripts.info().versionString();
  if (request == "PolyscopeVersion") return "URSoftware " + scripts.info().versionString() + " (simulated)";
  if (request == "isProgramSaved") return "true " + (program.loaded ? program.name : std::string("<unnamed>"));
  if (request == "shutdown") {
    (void)scripts.powerOff();
    return "Shutting down";
  }
  if (request == "quit") {
    quit = true;
    return "Disconnected";
  }
  return "could not understand: '" + request + "'";
}

Expected<std::unique_ptr<DashboardServer>> DashboardServer::start(const std::string& host, std::uint16_t port,
                                                                  SimRobot& robot, ScriptHost& scripts) {
  auto listener = TcpListener::listen(host, port);
  if (!listener) return tl::unexpected(listener.error());
  std::unique_ptr<DashboardServer> server(new DashboardServer(robot, scripts));
  server->m_clients.start(std::move(*listener), [s = server.get()](TcpSocket socket) { s->serve(std::move(socket)); },
                          {.acceptPoll = kAcceptPoll});
  return server;
}

DashboardServer::DashboardServer(SimRobot& robot, ScriptHost& scripts) : m_robot(robot), m_scripts(scripts) {}

DashboardServer::~DashboardServer() {
  stop();
}

void DashboardServer::stop() {
  m_clients.stop();
}

void DashboardServer::serve(TcpSocket socket) {
  if (!socket.sendAll(std::string(ur::kDashboardGreeting) + "\n", kSendTimeout)) return;
  std::string line;
  std::uint8_t buffer[1024];
  while (!m_clients.stopping()) {
    auto n = ur::receiveAvailable(socket, buffer, sizeof(buffer), kPollSlice);
    if (!n) return;
    for (std::size_t i = 0; i < *n; ++i) {
      const char c = static_cast<char>(buffer[i]);
      if (c != '\n') {
        if (line.size() < kMaxRequest) line.push_back(c);
        continue;
      }
      bool quit = false;
      const std::string reply = dashboardReply(line, m_robot, m_scripts, quit);
      line.clear();
      if (!socket.sendAll(reply + "\n", kSendTimeout) || quit) return;
    }
  }
}

}  // namespace skinlaser::sim
