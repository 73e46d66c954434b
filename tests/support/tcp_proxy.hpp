#pragma once
// A loopback TCP relay for fault-injection tests: a client connects to port(), the relay connects to the
// upstream server and forwards both directions. silenceClient() keeps reading what the client sends but
// no longer forwards it (the server sees a host that stopped writing, the client notices nothing);
// cut() closes both sides (a pulled cable); afterwards the relay accepts the next client again.
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <string>
#include <thread>

#include "devices/tcp_socket.hpp"

namespace skinlaser::test {

class TcpProxy {
 public:
  TcpProxy(std::string upstreamHost, std::uint16_t upstreamPort)
      : m_host(std::move(upstreamHost)), m_upstreamPort(upstreamPort) {
    auto l = devices::TcpListener::listen("127.0.0.1", 0);
    if (l) m_listener = std::move(*l);
    m_thread = std::thread([this] { run(); });
  }
  ~TcpProxy() {
    m_stop = true;
    if (m_thread.joinable()) m_thread.join();
  }
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  std::uint16_t port() const { return m_listener.port(); }
  void silenceClient() { m_silenced = true; }
  void cut() { m_cut = true; }
  /// Bytes forwarded from the client to the server so far.
  std::size_t forwardedUp() const { return m_up; }

 private:
  void run() {
    while (!m_stop) {
      relayOne();
      m_cut = false;
      m_silenced = false;
    }
  }

  void relayOne() {
    using namespace std::chrono_literals;
    devices::TcpSocket client, server;
    while (!m_stop && !client.isOpen()) {
      auto c = m_listener.accept(50ms);
      if (c) client = std::move(*c);
    }
    if (m_stop) return;
    auto s = devices::TcpSocket::connect(m_host, m_upstreamPort, 2000ms);
    if (!s) return;
    server = std::move(*s);
    char buffer[65536];
    while (!m_stop && !m_cut) {
      pollfd fds[2] = {{client.fd(), POLLIN, 0}, {server.fd(), POLLIN, 0}};
      if (::poll(fds, 2, 20) <= 0) continue;
      if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = ::recv(client.fd(), buffer, sizeof buffer, 0);
        if (n <= 0) break;
        if (!m_silenced) {
          if (!server.sendAll(buffer, static_cast<std::size_t>(n), 1000ms)) break;
          m_up += static_cast<std::size_t>(n);
        }
      }
      if (fds[1].revents & (POLLIN | POLLHUP | POLLERR)) {
        const ssize_t n = ::recv(server.fd(), buffer, sizeof buffer, 0);
        if (n <= 0) break;
        if (!client.sendAll(buffer, static_cast<std::size_t>(n), 1000ms)) break;
      }
    }
  }

  std::string m_host;
  std::uint16_t m_upstreamPort;
  devices::TcpListener m_listener;
  std::atomic<bool> m_stop{false}, m_silenced{false}, m_cut{false};
  std::atomic<std::size_t> m_up{0};
  std::thread m_thread;
};

}  // namespace skinlaser::test
