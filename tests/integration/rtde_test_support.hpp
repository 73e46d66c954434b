#pragma once
// Shared pieces of the RTDE loopback tests: a SimRobot stepped at its control rate on absolute deadlines
// (as the simulated cell's control thread does), a server on a free port, and a raw TCP client that
// speaks RTDE byte by byte for the tests that must misbehave.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "devices/rtde_client.hpp"
#include "devices/rtde_protocol.hpp"
#include "devices/tcp_socket.hpp"
#include "eventually.hpp"
#include "sim/rtde_server.hpp"
#include "sim/sim_robot.hpp"

namespace skinlaser::test {

namespace rtde = devices::rtde;
using namespace std::chrono_literals;

/// A SimRobot with a stepping thread.
class SteppedRobot {
 public:
  explicit SteppedRobot(double controlRate = 500.0, bool poweredOn = false)
      : m_robot(makeParams(controlRate, poweredOn)) {
    m_thread = std::thread([this] {
      const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(m_robot.controlPeriod()));
      auto next = std::chrono::steady_clock::now();
      while (!m_stop) {
        m_robot.step();
        next += period;
        std::this_thread::sleep_until(next);
      }
    });
  }
  ~SteppedRobot() {
    m_stop = true;
    m_thread.join();
  }
  sim::SimRobot& robot() { return m_robot; }

 private:
  static sim::SimRobotParams makeParams(double rate, bool poweredOn) {
    sim::SimRobotParams p;
    p.controlRate = rate;
    p.startPoweredOn = poweredOn;
    return p;
  }
  sim::SimRobot m_robot;
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

inline std::unique_ptr<sim::RtdeServer> startServer(sim::SimRobot& robot, const sim::RtdeServerParams& params = {},
                                                    std::uint16_t port = 0) {
  auto server = sim::RtdeServer::start("127.0.0.1", port, robot, params);
  EXPECT_TRUE(server.has_value()) << (server ? "" : server.error().message);
  return server ? std::move(*server) : nullptr;
}

inline std::unique_ptr<devices::RtdeClient> connectClient(std::uint16_t port) {
  auto client = devices::RtdeClient::connect("127.0.0.1", port);
  EXPECT_TRUE(client.has_value()) << (client ? "" : client.error().message);
  return client ? std::move(*client) : nullptr;
}

using skinlaser::test::eventually;

/// A client that writes raw bytes and reads whole packages.
class RawClient {
 public:
  explicit RawClient(std::uint16_t port) {
    auto s = devices::TcpSocket::connect("127.0.0.1", port, 2s);
    EXPECT_TRUE(s.has_value());
    if (s) m_socket = std::move(*s);
  }
  devices::TcpSocket& socket() { return m_socket; }
  bool send(const std::vector<std::uint8_t>& bytes) {
    return m_socket.sendAll(bytes.data(), bytes.size(), 2s).has_value();
  }
  /// The next package, or an error when the connection closed or nothing came within the guard.
  Expected<rtde::Package> receive(std::chrono::milliseconds guard = 5s) {
    std::uint8_t header[3];
    if (auto r = m_socket.recvExact(header, 3, guard); !r) return tl::unexpected(r.error());
    const std::size_t size = (std::size_t(header[0]) << 8) | header[1];
    std::vector<std::uint8_t> bytes(header, header + 3);
    bytes.resize(std::max<std::size_t>(size, 3));
    if (size > 3) {
      if (auto r = m_socket.recvExact(bytes.data() + 3, size - 3, guard); !r) return tl::unexpected(r.error());
    }
    return rtde::decodePackage(bytes);
  }
  /// The next package of a type, skipping others (data packages in between).
  Expected<rtde::Package> receive(rtde::PackageType type, std::chrono::milliseconds guard = 5s) {
    for (int i = 0; i < 10000; ++i) {
      auto p = receive(guard);
      if (!p || p->type == type) return p;
    }
    return makeError(ErrorCode::NotFound, "no package of the requested type");
  }
  /// True once the server closed the connection (reads everything until EOF).
  bool closedByServer(std::chrono::milliseconds guard = 10s) {
    const auto end = std::chrono::steady_clock::now() + guard;
    std::uint8_t sink[4096];
    while (std::chrono::steady_clock::now() < end) {
      auto r = m_socket.recvExact(sink, 1, 200ms);
      if (!r && r.error().code == ErrorCode::Io) return true;
    }
    return false;
  }

 private:
  devices::TcpSocket m_socket;
};

}  // namespace skinlaser::test
