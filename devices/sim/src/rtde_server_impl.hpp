#pragma once
// RtdeServer internals: the server (listener, accept thread, sessions, input ownership, statistics) and
// one session per client connection with its own thread (rtde_server_session.cpp).
#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include "devices/priority_inheritance_mutex.hpp"
#include "devices/tcp_socket.hpp"
#include "rtde_server_io.hpp"
#include "sim/rtde_server.hpp"

namespace skinlaser::sim {

class RtdeSession;

struct RtdeServer::Impl {
  Impl(SimRobot& r, const RtdeServerParams& p) : robot(r), params(p), io(r) {}

  SimRobot& robot;
  const RtdeServerParams params;
  RtdeServerIo io;
  devices::TcpListener listener;
  std::thread acceptThread;
  std::atomic<bool> stopping{false};

  mutable devices::PriorityInheritanceMutex sessionsMutex;  // the sessions are real-time threads
  std::vector<std::shared_ptr<RtdeSession>> sessions;
  std::uint64_t nextSessionId = 1;

  devices::PriorityInheritanceMutex ownersMutex;
  std::map<std::string, RtdeSession*> owners;  ///< input name -> the session writing it

  mutable devices::PriorityInheritanceMutex statsMutex;
  RtdeServerStats stats;

  devices::PriorityInheritanceMutex messagesMutex;
  std::deque<devices::rtde::TextMessage> received;

  devices::rtde::ControllerVersion version() const {
    return {params.controller.major, params.controller.minor, static_cast<std::uint32_t>(params.controller.bugfix),
            static_cast<std::uint32_t>(params.controller.build)};
  }
  void acceptLoop();
  void reapFinished(bool all);
  /// Claims every name for the session or none: returns, per name, whether another live session owns it.
  std::vector<bool> claimInputs(RtdeSession* session, const std::vector<std::string>& names);
  void releaseInputs(RtdeSession* session);
  void count(std::uint64_t RtdeServerStats::*field, std::uint64_t n = 1) {
    std::lock_guard lock(statsMutex);
    stats.*field += n;
  }
  void noteMessage(const devices::rtde::TextMessage& message);
};

class RtdeSession {
 public:
  RtdeSession(RtdeServer::Impl& server, devices::TcpSocket socket, std::uint64_t id);
  ~RtdeSession();
  RtdeSession(const RtdeSession&) = delete;
  RtdeSession& operator=(const RtdeSession&) = delete;

  void start();
  void requestStop() { m_stop = true; }
  void join();
  bool finished() const { return m_finished; }
  /// The client closed or reset the connection (its input claims can go to someone else).
  bool peerGone() const;
  void queueTextMessage(const devices::rtde::TextMessage& message);

 private:
  enum class End { None, ByPeer, Malformed, Slow, Stopped };
  struct OutputRecipe {
    std::vector<std::string> names;
    std::vector<RtdeServerIo::Getter> getters;
    double frequency = 0;
    std::uint64_t decimation = 1;  ///< send every decimation-th control cycle
  };
  struct InputRecipe {
    std::vector<std::string> names;
    std::vector<devices::rtde::FieldType> types;
  };

  void run();
  End readAvailable();
  End handle(const devices::rtde::Package& package);
  End onSetupOutputs(const devices::rtde::Package& package);
  End onSetupInputs(const devices::rtde::Package& package);
  End onData(const devices::rtde::Package& package);
  End malformed(const std::string& why);
  End refuse(devices::rtde::PackageType type, const std::string& why, std::vector<std::string> types);
  End send(const std::vector<std::uint8_t>& bytes);
  End sendMessage(const std::string& text, devices::rtde::MessageLevel level);
  End flushOutbox();
  void startStreaming();
  End streamTick(std::chrono::steady_clock::time_point now);
  /// Encodes and sends one data package of the output recipe from `snap`.
  End sendSnapshot(const RobotSnapshot& snap);

  RtdeServer::Impl& m_server;
  devices::TcpSocket m_socket;
  const std::uint64_t m_id;
  std::thread m_thread;
  std::atomic<bool> m_stop{false};
  std::atomic<bool> m_finished{false};
  devices::rtde::FrameReader m_frames;
  int m_version = 1;

  std::optional<OutputRecipe> m_output;
  std::map<std::uint8_t, InputRecipe> m_inputs;
  std::uint8_t m_lastInputId = 0;

  devices::PriorityInheritanceMutex m_outboxMutex;
  std::vector<devices::rtde::TextMessage> m_outbox;

  // Streaming: packages go out on robot cycles origin + k * decimation. The expected time of a cycle is
  // extrapolated from an anchor (a cycle and the steady-clock time it was first seen).
  bool m_streaming = false;
  std::uint64_t m_origin = 0, m_target = 0, m_anchorSeq = 0;
  std::chrono::steady_clock::time_point m_anchorTime, m_deadline, m_behindSince;
  bool m_behind = false;
};

}  // namespace skinlaser::sim
