// ThreadPerClientServer on a free loopback port: every client is served on its own thread, the threads of
// clients that left are joined while the server runs, stop() joins every thread with clients still
// connected, and the admission hook can refuse a client with a reply.
#include "sim/thread_per_client_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "devices/tcp_socket.hpp"
#include "eventually.hpp"

using namespace skinlaser;
using namespace std::chrono_literals;
using devices::TcpSocket;
using sim::ThreadPerClientServer;

namespace {

using skinlaser::test::eventually;

/// An echo server: each line comes back; "bye" or a closed connection ends the client's thread.
struct EchoServer {
  explicit EchoServer(ThreadPerClientServer::Admit admit = {}) {
    auto listener = devices::TcpListener::listen("127.0.0.1", 0);
    EXPECT_TRUE(listener) << listener.error().message;
    if (!listener) return;
    server.start(std::move(*listener), [this](TcpSocket socket) { serve(std::move(socket)); },
                 {.acceptPoll = 20ms, .admit = std::move(admit)});
  }

  void serve(TcpSocket socket) {
    ++started;
    while (!server.stopping()) {
      auto line = socket.recvLine(20ms, 256);
      if (!line) {
        if (line.error().code == ErrorCode::NotFound) continue;  // idle client
        break;
      }
      if (*line == "bye" || !socket.sendAll(*line + "\n", 500ms)) break;
    }
    ++returned;
  }

  std::atomic<int> started{0}, returned{0};
  ThreadPerClientServer server;  // last: stopped and joined before the counters go
};

TcpSocket connectTo(std::uint16_t port) {
  auto socket = TcpSocket::connect("127.0.0.1", port, 2s);
  EXPECT_TRUE(socket) << socket.error().message;
  return socket ? std::move(*socket) : TcpSocket();
}

::testing::AssertionResult echoes(TcpSocket& socket, const std::string& text) {
  if (auto sent = socket.sendAll(text + "\n", 1s); !sent)
    return ::testing::AssertionFailure() << "send: " << sent.error().message;
  auto line = socket.recvLine(2s);
  if (!line) return ::testing::AssertionFailure() << "receive: " << line.error().message;
  if (*line != text) return ::testing::AssertionFailure() << "got '" << *line << "'";
  return ::testing::AssertionSuccess();
}

/// Connects n clients and has each one answered, the last first: none waits for another to be served.
std::vector<TcpSocket> connectServed(std::uint16_t port, int n) {
  std::vector<TcpSocket> clients;
  for (int i = 0; i < n; ++i) clients.push_back(connectTo(port));
  for (std::size_t i = clients.size(); i-- > 0;) EXPECT_TRUE(echoes(clients[i], "client " + std::to_string(i)));
  return clients;
}

/// True once the server has closed the connection (a read ends with an error other than a timeout).
bool closedByServer(TcpSocket& socket) {
  auto line = socket.recvLine(2s);
  return !line && line.error().code != ErrorCode::NotFound;
}

TEST(ThreadPerClientServer, ServesEveryClientOnItsOwnThread) {
  EchoServer echo;
  ASSERT_NE(echo.server.port(), 0);
  const std::vector<TcpSocket> clients = connectServed(echo.server.port(), 4);
  EXPECT_EQ(echo.started, 4);
  EXPECT_EQ(echo.server.clientCount(), 4u);
  EXPECT_EQ(echo.server.threadCount(), 4u);
}

TEST(ThreadPerClientServer, JoinsTheThreadsOfClientsThatLeft) {
  EchoServer echo;
  std::vector<TcpSocket> clients = connectServed(echo.server.port(), 3);
  ASSERT_EQ(echo.server.threadCount(), 3u);

  ASSERT_TRUE(clients[0].sendAll("bye\n", 1s));  // the server ends this one
  clients[1].close();                            // this one hangs up
  EXPECT_TRUE(eventually([&] { return echo.returned == 2; }));
  EXPECT_TRUE(eventually([&] { return echo.server.threadCount() == 1; }));
  EXPECT_EQ(echo.server.clientCount(), 1u);
  EXPECT_TRUE(closedByServer(clients[0]));
  EXPECT_TRUE(echoes(clients[2], "still here"));

  // Short-lived clients do not pile up threads.
  for (int i = 0; i < 20; ++i) {
    TcpSocket brief = connectTo(echo.server.port());
    ASSERT_TRUE(echoes(brief, "brief " + std::to_string(i)));
  }
  EXPECT_TRUE(eventually([&] { return echo.server.threadCount() == 1; }));
  EXPECT_EQ(echo.started, 23);
  EXPECT_EQ(echo.server.clientCount(), 1u);
}

TEST(ThreadPerClientServer, StopJoinsEveryThreadWithClientsStillConnected) {
  EchoServer echo;
  std::vector<TcpSocket> clients = connectServed(echo.server.port(), 3);
  ASSERT_EQ(echo.server.clientCount(), 3u);

  const auto before = std::chrono::steady_clock::now();
  echo.server.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - before, 2s);
  EXPECT_TRUE(echo.server.stopping());
  EXPECT_EQ(echo.returned, 3);  // every serve function has returned: stop() joined their threads
  EXPECT_EQ(echo.server.clientCount(), 0u);
  EXPECT_EQ(echo.server.threadCount(), 0u);
  for (auto& c : clients) EXPECT_TRUE(closedByServer(c));
  echo.server.stop();  // idempotent
  EXPECT_EQ(echo.returned, 3);
}

TEST(ThreadPerClientServer, AdmissionHookRefusesWithAReply) {
  std::vector<std::size_t> liveSeen;
  EchoServer echo([&](TcpSocket& socket, std::size_t live) {
    liveSeen.push_back(live);
    if (live < 2) return true;
    (void)socket.sendAll("full\n", 500ms);
    return false;
  });
  TcpSocket a = connectTo(echo.server.port());
  ASSERT_TRUE(echoes(a, "a"));
  TcpSocket b = connectTo(echo.server.port());
  ASSERT_TRUE(echoes(b, "b"));

  TcpSocket refused = connectTo(echo.server.port());
  auto reply = refused.recvLine(2s);
  ASSERT_TRUE(reply) << reply.error().message;
  EXPECT_EQ(*reply, "full");
  EXPECT_TRUE(closedByServer(refused));
  EXPECT_EQ(echo.started, 2);

  // Once a client has left there is room again.
  ASSERT_TRUE(a.sendAll("bye\n", 1s));
  EXPECT_TRUE(eventually([&] { return echo.server.clientCount() == 1; }));
  TcpSocket c = connectTo(echo.server.port());
  EXPECT_TRUE(echoes(c, "c"));
  echo.server.stop();  // the hook's state outlives the accept thread
  EXPECT_EQ(liveSeen, (std::vector<std::size_t>{0, 1, 2, 1}));
}

}  // namespace
