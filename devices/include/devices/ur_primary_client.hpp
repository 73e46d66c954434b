#pragma once
// Client of a UR controller's primary (30001) or secondary (30002) interface. connect() reads the version
// message the controller sends first; a reader thread then drains the 10 Hz stream, publishing the latest
// ROBOT_STATE (with a sequence number and the host time it arrived) and queueing robot messages (runtime
// exceptions with line/column, error codes, text, safety mode changes). sendScript() uploads a complete
// URScript program (`def name():` ... `end`); on 30001/30002 a `def` program replaces the running one.
// Nothing blocks a caller longer than the timeout it passes; the destructor stops and joins the thread.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "devices/tcp_socket.hpp"
#include "devices/ur_primary_protocol.hpp"

namespace skinlaser::devices::ur {

struct PrimaryClientOptions {
  std::chrono::milliseconds connectTimeout{3000};
  std::chrono::milliseconds versionTimeout{3000};  ///< for the version message after connecting
  std::chrono::milliseconds sendTimeout{2000};
  std::size_t messageQueueCapacity = 256;  ///< oldest messages are dropped (and counted) beyond this
};

struct PrimaryStateSample {
  std::uint64_t seq = 0;  ///< ROBOT_STATE packages received on this connection; 1 for the first
  std::chrono::steady_clock::time_point receivedAt;
  RobotState state;  ///< the latest package as received (sub-packages it lacked are empty, not reused)
};

struct ReceivedMessage {
  std::uint64_t seq = 0;  ///< robot messages received on this connection (the version message is 1)
  std::chrono::steady_clock::time_point receivedAt;
  RobotMessage message;
};

class PrimaryClient {
 public:
  /// Connects, waits for the controller's VERSION message and starts the reader thread.
  static Expected<std::unique_ptr<PrimaryClient>> connect(const std::string& host, std::uint16_t port,
                                                          const PrimaryClientOptions& options = {});
  ~PrimaryClient();
  PrimaryClient(const PrimaryClient&) = delete;
  PrimaryClient& operator=(const PrimaryClient&) = delete;

  const VersionMessage& version() const { return m_version; }

  /// The latest ROBOT_STATE, or nullopt if none arrived yet.
  std::optional<PrimaryStateSample> latestState() const;
  /// Waits up to `timeout` for a ROBOT_STATE with seq > afterSeq.
  std::optional<PrimaryStateSample> waitForState(std::uint64_t afterSeq, std::chrono::milliseconds timeout) const;

  /// Removes and returns every queued message, oldest first.
  std::vector<ReceivedMessage> takeMessages();
  /// Removes and returns the oldest queued message, waiting up to `timeout` for one.
  std::optional<ReceivedMessage> waitForMessage(std::chrono::milliseconds timeout);
  /// The newest queued message that `match` accepts, received at or after `since`, waiting up to `timeout`
  /// for one; the queue is left as it was (a later takeMessages still returns it).
  std::optional<ReceivedMessage> findMessage(const std::function<bool(const ReceivedMessage&)>& match,
                                             std::chrono::steady_clock::time_point since,
                                             std::chrono::milliseconds timeout) const;
  std::uint64_t droppedMessages() const;

  /// Uploads a complete program. The text must start with `def <name>():` or `sec <name>():` in column 0,
  /// indent every body line and end with `end` in column 0 (UR Script Manual, "Connecting to URControl");
  /// otherwise nothing is sent and the error names the offending line. A final '\n' is added if missing.
  Expected<void> sendScript(const std::string& program);
  /// Sends one plain command line, e.g. "stop program", "power on", "set robotmode run".
  Expected<void> sendCommand(const std::string& command);

  /// False once the stream ended or was malformed; lastError() says why.
  bool isConnected() const;
  std::optional<Error> lastError() const;

 private:
  PrimaryClient(TcpSocket socket, PrimaryClientOptions options);
  Expected<void> readVersion();
  /// Reads once (up to `timeout`) and handles every complete package; false when the stream failed.
  bool pump(std::chrono::milliseconds timeout);
  void readLoop();
  void handlePackage(Package&& package);
  void fail(Error error);
  Expected<void> sendText(const std::string& text);

  TcpSocket m_socket;
  VersionMessage m_version;
  PrimaryClientOptions m_options;
  PackageFramer m_framer;  // reader thread only (after construction)

  mutable std::mutex m_mutex;
  mutable std::condition_variable m_changed;
  std::optional<PrimaryStateSample> m_latest;
  std::deque<ReceivedMessage> m_messages;
  std::uint64_t m_messageSeq = 1;  // the version message was the first
  std::uint64_t m_dropped = 0;
  bool m_connected = true;
  std::optional<Error> m_error;
  bool m_stop = false;

  std::mutex m_sendMutex;
  std::thread m_thread;
};

/// Checks the framing rules sendScript() enforces; returns the program's name.
Expected<std::string> checkScriptProgram(const std::string& program);

/// Reads whatever is available (up to `capacity` bytes) within `timeout`: 0 when nothing arrived,
/// ErrorCode::Io when the peer closed the connection. Used by the primary client and the simulated servers.
Expected<std::size_t> receiveAvailable(TcpSocket& socket, std::uint8_t* buffer, std::size_t capacity,
                                       std::chrono::milliseconds timeout);

}  // namespace skinlaser::devices::ur
