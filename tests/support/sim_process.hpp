#pragma once
// Starts `skinlaser sim` as a child process for integration tests, waits for its `ready` line and
// parses the endpoints it prints; stops it with SIGTERM (SIGKILL after a grace period) on destruction.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "port_offsets.hpp"

namespace skinlaser::test {

class SimProcess {
 public:
  /// Launches LASER_BINARY sim --port-offset <offset> <extra...>; the offset is derived from the test
  /// process id so that parallel ctest jobs do not collide, and retried if the ports are taken.
  explicit SimProcess(std::vector<std::string> extra = {}) {
    for (int attempt = 0; attempt < 6 && !m_ready; ++attempt) {
      m_offset = PortOffsets{2000, 250, 100, 7}.at(attempt);
      launch(extra);
    }
  }
  ~SimProcess() { stop(); }
  SimProcess(const SimProcess&) = delete;
  SimProcess& operator=(const SimProcess&) = delete;

  bool ready() const { return m_ready; }
  int portOffset() const { return m_offset; }
  const std::string& readyLine() const { return m_readyLine; }
  const std::string& output() const { return m_output; }
  /// Endpoint printed in the ready line, e.g. endpoint("rtde") -> "30004" (+ offset applied).
  std::string endpoint(const std::string& name) const {
    auto it = m_endpoints.find(name);
    return it == m_endpoints.end() ? std::string() : it->second;
  }
  int port(const std::string& name) const { return std::atoi(endpoint(name).c_str()); }
  pid_t pid() const { return m_pid; }

  /// SIGTERM, wait up to 10 s; returns the exit status (or -1 if it had to be killed).
  int stop() {
    if (m_pid <= 0) return m_status;
    ::kill(m_pid, SIGTERM);
    for (int i = 0; i < 200; ++i) {
      int st = 0;
      if (::waitpid(m_pid, &st, WNOHANG) == m_pid) {
        m_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        m_pid = -1;
        closeOut();
        return m_status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(m_pid, SIGKILL);
    ::waitpid(m_pid, nullptr, 0);
    m_pid = -1;
    m_status = -1;
    closeOut();
    return m_status;
  }

 private:
  void launch(const std::vector<std::string>& extra) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    m_pid = ::fork();
    if (m_pid == 0) {
      ::dup2(fds[1], 1);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<std::string> args = {LASER_BINARY, "sim", "--port-offset", std::to_string(m_offset)};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    m_out = fds[0];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::string line;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{m_out, POLLIN, 0};
      if (::poll(&p, 1, 200) <= 0) continue;
      char c;
      const ssize_t n = ::read(m_out, &c, 1);
      if (n <= 0) break;  // child exited (e.g. ports in use)
      m_output.push_back(c);
      if (c != '\n') {
        line.push_back(c);
        continue;
      }
      if (line.rfind("ready", 0) == 0) {
        m_readyLine = line;
        parseReady(line);
        m_ready = true;
        return;
      }
      line.clear();
    }
    stop();
  }
  void parseReady(const std::string& line) {
    std::istringstream is(line.substr(5));
    std::string tok;
    while (is >> tok) {
      const auto eq = tok.find('=');
      if (eq != std::string::npos) m_endpoints[tok.substr(0, eq)] = tok.substr(eq + 1);
    }
  }
  void closeOut() {
    if (m_out >= 0) ::close(m_out);
    m_out = -1;
  }

  pid_t m_pid = -1;
  int m_out = -1;
  int m_status = 0;
  int m_offset = 0;
  bool m_ready = false;
  std::string m_readyLine, m_output;
  std::map<std::string, std::string> m_endpoints;
};

}  // namespace skinlaser::test
