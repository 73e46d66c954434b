#pragma once
// The connection handling the simulated cell's TCP servers share: an accept thread polls a listener and
// serves every client it admits on a thread of its own; the threads of clients that have left are joined
// by the accept thread as it goes. stop() ends the accept loop and joins every client thread, so each
// serve function must return soon after stopping() turns true (the servers' read loops poll it).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include "devices/tcp_socket.hpp"

namespace skinlaser::sim {

class ThreadPerClientServer {
 public:
  /// Serves one client until it leaves or the server stops; runs on the client's own thread.
  using Serve = std::function<void(devices::TcpSocket socket)>;
  /// Whether a newly accepted client is served; `live` counts the clients being served. A refused client
  /// is disconnected after the call, which may first send it a reply. Runs on the accept thread.
  using Admit = std::function<bool(devices::TcpSocket& socket, std::size_t live)>;

  struct Options {
    std::chrono::milliseconds acceptPoll{100};  ///< how long one accept waits before the stop flag is read again
    Admit admit;                                ///< empty: every client is served
  };

  ThreadPerClientServer() = default;
  /// Stops (see stop()); the listener closes here.
  ~ThreadPerClientServer();
  ThreadPerClientServer(const ThreadPerClientServer&) = delete;
  ThreadPerClientServer& operator=(const ThreadPerClientServer&) = delete;

  /// Starts the accept thread on `listener`; called once.
  void start(devices::TcpListener listener, Serve serve, Options options);
  /// Ends the accept loop, then joins every client thread. Idempotent.
  void stop();
  /// True from the start of stop(): serve functions return when they see it.
  bool stopping() const { return m_stop; }
  /// The port the listener is bound to (0 before start()).
  std::uint16_t port() const { return m_port; }
  /// Clients whose serve function has not returned yet.
  std::size_t clientCount() const;
  /// Client threads not joined yet: the clients being served and those that left within the last accept poll.
  std::size_t threadCount() const;

 private:
  struct Client {
    std::thread thread;
    std::atomic<bool> finished{false};
  };

  void acceptLoop();
  void reapFinished();

  devices::TcpListener m_listener;
  std::uint16_t m_port = 0;
  Serve m_serve;
  Options m_options;
  std::atomic<bool> m_stop{false};
  mutable std::mutex m_mutex;
  std::list<Client> m_clients;
  std::thread m_acceptThread;
};

}  // namespace skinlaser::sim
