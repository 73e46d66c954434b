#pragma once
// RTDE client driver (UR controller port 30004). Connects, negotiates protocol version 2 (falling back
// to 1), reads the controller version (major < 5: CB3, at most 125 Hz; else 500 Hz), sets up one output
// recipe (always with "timestamp") and any number of input recipes, starts and pauses the stream, sends
// input packages and text messages. A reader thread drains the socket the whole time (the controller
// drops clients that stop reading) and publishes every data package as a numbered snapshot with the
// controller timestamp and the local receive time. A reading is stale when the link is down, the stream
// is not started, no package arrived for more than stalePeriods output periods, or the controller
// timestamp did not increase; stale data is flagged, never passed off as fresh. reconnect() opens a new
// connection and resends the version request, the recipes and start.
//
// Threads: the control calls (setup*, start, pause, send*, reconnect, disconnect) may come from any one
// thread at a time (they are serialised); latest(), waitForState(), takeHistory(), health() and
// takeTextMessages() may be called from any thread. Every call returns within its timeout.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "devices/rtde_protocol.hpp"
#include "pipeline/error.hpp"

namespace skinlaser::devices {

struct RtdeClientParams {
  std::chrono::milliseconds connectTimeout{2000};
  std::chrono::milliseconds replyTimeout{1000};  ///< per request (V, v, O, I, S, P)
  std::chrono::milliseconds sendTimeout{500};
  std::size_t historyCapacity = 2048;  ///< packages kept for takeHistory(); the oldest are dropped
  double stalePeriods = 2.0;           ///< a reading older than this many output periods is stale
  int realtimePriority = 0;            ///< SCHED_FIFO priority of the reader thread; 0 = normal scheduling
};

/// The names and controller-confirmed types of the output recipe.
struct RtdeOutputRecipe {
  std::vector<std::string> names;
  std::vector<rtde::FieldType> types;
  std::size_t timestampIndex = 0;
  /// Index of a name, or nullopt.
  std::optional<std::size_t> indexOf(const std::string& name) const;
};

/// One data package from the controller.
struct RtdeState {
  std::uint64_t seq = 0;      ///< local package number, +1 per published package (continues across reconnects)
  double controllerTime = 0;  ///< s, the package's "timestamp" (controller time since boot)
  std::chrono::steady_clock::time_point receivedAt;  ///< local monotonic receive time
  std::shared_ptr<const RtdeOutputRecipe> recipe;
  std::vector<rtde::Value> values;  ///< in recipe order

  const rtde::Value* find(const std::string& name) const;
  /// The value of a variable as T (e.g. rtde::Vector6d for actual_q); an error names the variable when it
  /// is not in the recipe or has another type.
  template <class T>
  Expected<T> get(const std::string& name) const {
    const rtde::Value* v = find(name);
    if (!v) return makeError(ErrorCode::NotFound, "RTDE variable '" + name + "' is not in the output recipe");
    if (const T* t = std::get_if<T>(v)) return *t;
    return makeError(ErrorCode::InvalidArgument,
                     "RTDE variable '" + name + "' is " + std::string(rtde::toString(rtde::typeOf(*v))));
  }
};

/// The latest state with its freshness, judged when latest() was called.
struct RtdeReading {
  std::optional<RtdeState> state;
  bool stale = true;
  std::string staleReason;  ///< empty when fresh
};

struct RtdeHealth {
  bool connected = false;
  bool started = false;
  bool stale = true;
  std::string reason;                 ///< why stale, or why the link went down
  std::uint64_t packages = 0;         ///< data packages published (since construction)
  std::uint64_t timestampFaults = 0;  ///< packages dropped because their timestamp did not increase
  std::uint64_t gaps = 0;             ///< timestamp steps over 1.5 output periods (packages the controller skipped)
  std::uint64_t historyDropped = 0;   ///< packages pushed out of the bounded history unread
  std::uint64_t reconnects = 0;
};

class RtdeClient {
 public:
  /// Connects and negotiates; fails with a message naming the host and the step that failed.
  static Expected<std::unique_ptr<RtdeClient>> connect(const std::string& host, std::uint16_t port = rtde::kDefaultPort,
                                                       const RtdeClientParams& params = {});
  ~RtdeClient();
  RtdeClient(const RtdeClient&) = delete;
  RtdeClient& operator=(const RtdeClient&) = delete;

  int protocolVersion() const;
  rtde::ControllerVersion controllerVersion() const;
  double maxFrequency() const;     ///< Hz, 125 (CB3) or 500
  double outputFrequency() const;  ///< Hz, of the current output recipe (0 before setupOutputs)

  /// Sets up the output recipe; "timestamp" is appended if missing. frequency 0 means the controller's
  /// maximum; otherwise (0, maxFrequency()]. NOT_FOUND names the variable. Only while not started.
  Expected<std::shared_ptr<const RtdeOutputRecipe>> setupOutputs(std::vector<std::string> names, double frequency = 0);
  /// Sets up an input recipe and returns its id; NOT_FOUND and IN_USE name the variable.
  Expected<std::uint8_t> setupInputs(const std::vector<std::string>& names);
  /// Starts the stream (needs an output recipe).
  Expected<void> start();
  Expected<void> pause();
  /// Sends one input package; the values must match the recipe's types in order.
  Expected<void> send(std::uint8_t recipeId, const std::vector<rtde::Value>& values);
  /// Protocol version 2 only (version 1 has no client-to-controller text message).
  Expected<void> sendTextMessage(const std::string& message, const std::string& source = "skinlaser",
                                 rtde::MessageLevel level = rtde::MessageLevel::Info);
  /// Messages the controller sent (bounded to the last 256).
  std::vector<rtde::TextMessage> takeTextMessages();

  RtdeReading latest() const;
  /// Waits for a package with seq > afterSeq; fails on timeout or when the link goes down.
  Expected<RtdeState> waitForState(std::uint64_t afterSeq, std::chrono::milliseconds timeout) const;
  /// All packages since the last call, oldest first (bounded by historyCapacity).
  std::vector<RtdeState> takeHistory();
  /// Called on the reader thread for every published package; keep it short. Set before start().
  void setStateCallback(std::function<void(const RtdeState&)> callback);

  RtdeHealth health() const;
  /// How the reader thread is scheduled: "SCHED_FIFO 80", "normal", or "normal (<why the priority was refused>)".
  std::string readerScheduling() const;
  bool isConnected() const;
  /// Closes the connection (if any), connects again and restores the recipes and the started state. Input
  /// recipe ids returned before stay valid (they are mapped to the new connection's ids).
  Expected<void> reconnect();
  void disconnect();

  struct Impl;

 private:
  explicit RtdeClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::devices
