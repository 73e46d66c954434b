#pragma once
// RtdeClient internals, shared by rtde_client.cpp (connection, requests, recipes) and
// rtde_client_reader.cpp (the reader thread, published state, staleness).
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "devices/priority_inheritance_mutex.hpp"
#include "devices/rtde_client.hpp"
#include "devices/tcp_socket.hpp"

namespace skinlaser::devices {

struct RtdeClient::Impl {
  using Clock = std::chrono::steady_clock;

  struct InputRecipe {
    std::uint8_t userId = 0;  ///< the id returned to the caller
    std::uint8_t wireId = 0;  ///< the id on the current connection
    std::vector<std::string> names;
    std::vector<rtde::FieldType> types;
  };
  struct InputSetup {
    std::uint8_t wireId = 0;
    std::vector<rtde::FieldType> types;
  };

  Impl(std::string h, std::uint16_t p, const RtdeClientParams& pr) : host(std::move(h)), port(p), params(pr) {}

  // Fixed at construction.
  const std::string host;
  const std::uint16_t port;
  const RtdeClientParams params;

  std::mutex commandMutex;  ///< serialises the control calls

  // The connection. Replaced only with the reader stopped.
  TcpSocket socket;
  PriorityInheritanceMutex sendMutex;
  std::thread reader;
  std::atomic<bool> stopReader{false};
  std::atomic<bool> linkUp{false};
  std::atomic<int> protocolVersion{1};

  // Replies to requests (reader -> control thread).
  PriorityInheritanceMutex replyMutex;
  std::condition_variable_any replyCv;
  std::deque<rtde::Package> replies;

  // Recipes, published state and counters.
  // The reader (a real-time thread) shares these with the control thread: the locks inherit priority.
  mutable PriorityInheritanceMutex stateMutex;
  mutable std::condition_variable_any stateCv;
  std::string linkError = "not connected";
  std::string readerScheduling = "not started";
  rtde::ControllerVersion controllerVersion;
  std::shared_ptr<const RtdeOutputRecipe> outputRecipe;
  std::uint8_t outputRecipeId = 0;
  double outputFrequency = 0;
  std::vector<std::string> requestedOutputNames;
  double requestedFrequency = 0;
  std::vector<InputRecipe> inputRecipes;
  bool started = false;
  Clock::time_point startedAt;
  std::optional<RtdeState> latest;
  std::deque<RtdeState> history;
  bool haveLastTimestamp = false;
  double lastTimestamp = 0;
  bool timestampFault = false;
  double faultTimestamp = 0;
  std::uint64_t seq = 0;
  RtdeHealth counters;
  std::deque<rtde::TextMessage> messages;

  PriorityInheritanceMutex callbackMutex;
  std::function<void(const RtdeState&)> callback;

  // rtde_client.cpp
  Expected<void> open();
  void closeConnection(const std::string& why);
  Expected<void> sendBytes(const std::vector<std::uint8_t>& bytes);
  Expected<rtde::Package> request(const std::vector<std::uint8_t>& bytes, rtde::PackageType replyType);
  Expected<std::shared_ptr<const RtdeOutputRecipe>> doSetupOutputs(std::vector<std::string> names, double frequency);
  Expected<InputSetup> doSetupInputs(const std::vector<std::string>& names);
  Expected<void> doStart();
  Expected<void> doPause();
  std::string where() const { return host + ":" + std::to_string(port); }

  // rtde_client_reader.cpp
  void startReader();
  void stopReaderThread();
  void readerLoop();
  void handlePackage(rtde::Package&& package);
  void onDataPackage(const std::vector<std::uint8_t>& payload);
  void markLinkDown(const std::string& why);
  RtdeReading readingLocked(Clock::time_point now) const;
};

}  // namespace skinlaser::devices
