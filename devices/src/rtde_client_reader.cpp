// RtdeClient's reader thread: drains the socket without pause, splits packages, routes replies to the
// waiting request, and publishes data packages with a local sequence number and receive time. A data
// package whose controller timestamp does not increase is counted and not published (the reading turns
// stale until a newer one arrives); a package that does not match the recipe is a protocol error.
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "devices/realtime_thread.hpp"
#include "rtde_client_impl.hpp"

namespace skinlaser::devices {

namespace {
constexpr int kPollMs = 20;  // stop latency of the reader
constexpr std::size_t kMaxMessages = 256;
}  // namespace

void RtdeClient::Impl::startReader() {
  stopReader = false;
  reader = std::thread([this] { readerLoop(); });
}

void RtdeClient::Impl::stopReaderThread() {
  stopReader = true;
  if (reader.joinable()) reader.join();
  stopReader = false;
}

void RtdeClient::Impl::markLinkDown(const std::string& why) {
  if (linkUp.exchange(false)) {
    {
      std::lock_guard lock(stateMutex);
      linkError = why;
    }
    if (socket.isOpen()) ::shutdown(socket.fd(), SHUT_RDWR);  // the controller sees the link end too
  }
  { std::lock_guard lock(replyMutex); }
  replyCv.notify_all();
  stateCv.notify_all();
}

void RtdeClient::Impl::readerLoop() {
  {
    const std::string scheduling = enterRealtime(params.realtimePriority);
    std::lock_guard lock(stateMutex);
    readerScheduling = scheduling;
  }
  std::vector<std::uint8_t> buffer(64 * 1024);
  rtde::FrameReader frames;
  const int fd = socket.fd();
  while (!stopReader && linkUp) {
    pollfd p{fd, POLLIN, 0};
    const int rc = ::poll(&p, 1, kPollMs);
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) return markLinkDown(std::string("poll failed: ") + std::strerror(errno));
    if (rc == 0) continue;
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (n == 0) return markLinkDown("connection closed by the controller");
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      return markLinkDown(std::string("receive failed: ") + std::strerror(errno));
    }
    frames.feed({buffer.data(), static_cast<std::size_t>(n)});
    for (;;) {
      auto next = frames.next();
      if (!next) return markLinkDown("protocol error: " + next.error().message);
      if (!*next) break;
      handlePackage(std::move(**next));
      if (!linkUp) return;
    }
  }
}

void RtdeClient::Impl::handlePackage(rtde::Package&& package) {
  switch (package.type) {
    case rtde::PackageType::DataPackage:
      onDataPackage(package.payload);
      return;
    case rtde::PackageType::TextMessage: {
      auto message = rtde::decodeTextMessage(protocolVersion, package.payload);
      rtde::TextMessage m = message ? *message
                                    : rtde::TextMessage{"undecodable text message: " + message.error().message, "",
                                                        rtde::MessageLevel::Warning};
      std::lock_guard lock(stateMutex);
      messages.push_back(std::move(m));
      if (messages.size() > kMaxMessages) messages.pop_front();
      return;
    }
    default: {
      std::lock_guard lock(replyMutex);
      replies.push_back(std::move(package));
    }
      replyCv.notify_all();
      return;
  }
}

void RtdeClient::Impl::onDataPackage(const std::vector<std::uint8_t>& payload) {
  const auto now = Clock::now();
  std::shared_ptr<const RtdeOutputRecipe> recipe;
  std::uint8_t expectedId = 0;
  {
    std::lock_guard lock(stateMutex);
    recipe = outputRecipe;
    expectedId = outputRecipeId;
  }
  if (!recipe) return markLinkDown("protocol error: data package before any output recipe");
  const int version = protocolVersion;
  auto decoded = rtde::decodeDataPackage(payload, rtde::outputsCarryRecipeId(version), recipe->types);
  if (!decoded)
    return markLinkDown("protocol error: data package does not match the output recipe: " + decoded.error().message);
  if (decoded->recipeId && *decoded->recipeId != expectedId) {
    return markLinkDown("protocol error: data package for recipe " + std::to_string(*decoded->recipeId) +
                        ", expected " + std::to_string(expectedId));
  }
  const double timestamp = std::get<double>(decoded->values[recipe->timestampIndex]);

  RtdeState state;
  std::function<void(const RtdeState&)> cb;
  {
    std::lock_guard lock(stateMutex);
    if (!std::isfinite(timestamp) || (haveLastTimestamp && !(timestamp > lastTimestamp))) {
      timestampFault = true;
      faultTimestamp = timestamp;
      ++counters.timestampFaults;
      return;
    }
    if (haveLastTimestamp && outputFrequency > 0 && timestamp - lastTimestamp > 1.5 / outputFrequency) ++counters.gaps;
    haveLastTimestamp = true;
    lastTimestamp = timestamp;
    timestampFault = false;
    state.seq = ++seq;
    state.controllerTime = timestamp;
    state.receivedAt = now;
    state.recipe = recipe;
    state.values = std::move(decoded->values);
    latest = state;
    history.push_back(state);
    if (history.size() > params.historyCapacity) {
      history.pop_front();
      ++counters.historyDropped;
    }
    ++counters.packages;
  }
  stateCv.notify_all();
  {
    std::lock_guard lock(callbackMutex);
    cb = callback;
  }
  if (cb) cb(state);
}

RtdeReading RtdeClient::Impl::readingLocked(Clock::time_point now) const {
  RtdeReading r;
  r.state = latest;
  auto ms = [](Clock::duration d) { return std::to_string(std::chrono::duration<double, std::milli>(d).count()); };
  if (!linkUp) {
    r.staleReason = "RTDE link down: " + linkError;
  } else if (!started) {
    r.staleReason = "RTDE stream not started";
  } else if (timestampFault) {
    r.staleReason = "RTDE controller timestamp did not increase (" + std::to_string(faultTimestamp) + " s after " +
                    std::to_string(lastTimestamp) + " s)";
  } else if (!latest || latest->receivedAt < startedAt) {
    r.staleReason = "no RTDE data package since start (" + ms(now - startedAt) + " ms)";
  } else {
    const auto limit = std::chrono::duration<double>(params.stalePeriods / outputFrequency);
    const auto age = now - latest->receivedAt;
    if (age > limit) {
      r.staleReason = "no RTDE data package for " + ms(age) + " ms (limit " +
                      ms(std::chrono::duration_cast<Clock::duration>(limit)) + " ms)";
    }
  }
  r.stale = !r.staleReason.empty();
  return r;
}

}  // namespace skinlaser::devices
