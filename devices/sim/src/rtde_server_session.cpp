// One RTDE client connection of the simulated controller: package handling (V v O I S P U M) and the
// output stream. Replies use the connection's negotiated protocol version (1 until a V is accepted).
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cmath>
#include <ctime>

#include "devices/rtde_variables.hpp"
#include "rtde_server_impl.hpp"

namespace skinlaser::sim {

namespace rtde = devices::rtde;
using rtde::PackageType;
using Clock = std::chrono::steady_clock;

namespace {
constexpr auto kIdlePoll = std::chrono::milliseconds(20);  // stop latency when nothing is due
}  // namespace

RtdeSession::RtdeSession(RtdeServer::Impl& server, devices::TcpSocket socket, std::uint64_t id)
    : m_server(server), m_socket(std::move(socket)), m_id(id) {}

RtdeSession::~RtdeSession() {
  requestStop();
  join();
}

void RtdeSession::start() {
  m_thread = std::thread([this] { run(); });
}

void RtdeSession::join() {
  if (m_thread.joinable()) m_thread.join();
}

bool RtdeSession::peerGone() const {
  pollfd p{m_socket.fd(), POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}

void RtdeSession::queueTextMessage(const rtde::TextMessage& message) {
  std::lock_guard lock(m_outboxMutex);
  m_outbox.push_back(message);
}

void RtdeSession::run() {
  (void)m_server.robot.enterRealtime();  // it reads the watchdog's input and streams the outputs
  End end = End::None;
  while (end == End::None) {
    if (m_stop || m_server.stopping) {
      end = End::Stopped;
      break;
    }
    if ((end = flushOutbox()) != End::None) break;
    auto now = Clock::now();
    Clock::duration wait = kIdlePoll;
    if (m_streaming) wait = std::clamp<Clock::duration>(m_deadline - now, Clock::duration::zero(), kIdlePoll);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wait).count();
    timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    pollfd p{m_socket.fd(), POLLIN, 0};
    const int rc = ::ppoll(&p, 1, &ts, nullptr);
    if (rc < 0 && errno != EINTR) end = End::ByPeer;
    if (rc > 0) end = readAvailable();
    if (end == End::None && !m_inputs.empty()) m_server.robot.noteInputsPolled(true);  // the watchdog's reader ran
    if (end == End::None && m_streaming && Clock::now() >= m_deadline) end = streamTick(Clock::now());
  }
  if (!m_inputs.empty()) m_server.robot.noteInputsPolled(false);
  m_server.releaseInputs(this);  // before the socket closes (claimInputs may look at our socket)
  m_socket.close();
  switch (end) {
    case End::ByPeer:
      m_server.count(&RtdeServerStats::closedByPeer);
      break;
    case End::Malformed:
      m_server.count(&RtdeServerStats::closedMalformed);
      break;
    case End::Slow:
      m_server.count(&RtdeServerStats::droppedSlow);
      break;
    default:
      break;
  }
  m_finished = true;
}

RtdeSession::End RtdeSession::readAvailable() {
  std::uint8_t buffer[16 * 1024];
  const ssize_t n = ::recv(m_socket.fd(), buffer, sizeof(buffer), MSG_DONTWAIT);
  if (n == 0) return End::ByPeer;
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? End::None : End::ByPeer;
  m_frames.feed({buffer, static_cast<std::size_t>(n)});
  for (;;) {
    auto next = m_frames.next();
    if (!next) return malformed(next.error().message);
    if (!*next) return End::None;
    if (End e = handle(**next); e != End::None) return e;
  }
}

RtdeSession::End RtdeSession::handle(const rtde::Package& pkg) {
  switch (pkg.type) {
    case PackageType::RequestProtocolVersion: {
      auto version = rtde::decodeRequestProtocolVersion(pkg.payload);
      if (!version) return malformed(version.error().message);
      const bool accepted = *version >= 1 && *version <= m_server.params.maxProtocolVersion;
      if (accepted) m_version = *version;
      return send(rtde::encodeAccepted(PackageType::RequestProtocolVersion, accepted));
    }
    case PackageType::GetUrControlVersion:
      if (auto ok = rtde::decodeEmpty(pkg.payload); !ok) return malformed(ok.error().message);
      return send(rtde::encodeControllerVersion(m_server.version()));
    case PackageType::SetupOutputs:
      return onSetupOutputs(pkg);
    case PackageType::SetupInputs:
      return onSetupInputs(pkg);
    case PackageType::Start:
      if (auto ok = rtde::decodeEmpty(pkg.payload); !ok) return malformed(ok.error().message);
      if (!m_output) {
        if (End e = sendMessage("RTDE: set up at least one output before start", rtde::MessageLevel::Error);
            e != End::None) {
          return e;
        }
        return send(rtde::encodeAccepted(PackageType::Start, false));
      }
      if (End e = send(rtde::encodeAccepted(PackageType::Start, true)); e != End::None) return e;
      if (!m_streaming) startStreaming();
      return End::None;
    case PackageType::Pause:
      if (auto ok = rtde::decodeEmpty(pkg.payload); !ok) return malformed(ok.error().message);
      m_streaming = false;
      return send(rtde::encodeAccepted(PackageType::Pause, true));
    case PackageType::DataPackage:
      return onData(pkg);
    case PackageType::TextMessage: {
      auto message = rtde::decodeTextMessage(m_version, pkg.payload);
      if (!message) return malformed(message.error().message);
      m_server.noteMessage(*message);
      return End::None;
    }
  }
  return malformed("unexpected package");
}

RtdeSession::End RtdeSession::onSetupOutputs(const rtde::Package& pkg) {
  auto request = rtde::decodeSetupOutputs(m_version, pkg.payload);
  if (!request) return malformed(request.error().message);
  const double maxHz = rtde::maxFrequency(m_server.version());
  const double hz = m_version >= 2 ? request->frequency : maxHz;
  if (m_streaming) return refuse(PackageType::SetupOutputs, "RTDE: pause before changing the output recipe", {});
  if (!std::isfinite(hz) || hz <= 0 || hz > maxHz) {
    return refuse(PackageType::SetupOutputs,
                  "RTDE: output frequency " + std::to_string(hz) + " Hz outside (0, " + std::to_string(maxHz) + "]",
                  {});
  }
  if (request->names.empty() || pkg.payload.size() - (m_version >= 2 ? 8 : 0) > rtde::kMaxNameListBytes) {
    return refuse(PackageType::SetupOutputs, "RTDE: output recipe empty or over 2048 bytes of names", {});
  }
  OutputRecipe recipe;
  std::vector<std::string> types;
  bool ok = true;
  for (const std::string& name : request->names) {
    const rtde::Variable* var = rtde::findOutput(name);
    auto getter = var ? m_server.io.outputGetter(name) : std::nullopt;
    ok = ok && getter.has_value();
    types.emplace_back(getter ? rtde::toString(var->type) : rtde::kNotFound);
    if (getter) recipe.getters.push_back(std::move(*getter));
  }
  if (!ok) return send(*rtde::encodeSetupOutputsReply(m_version, {0, types}));  // the previous recipe stays
  recipe.names = request->names;
  recipe.frequency = hz;
  const double cyclesPerPackage = 1.0 / (hz * m_server.robot.controlPeriod());
  recipe.decimation = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::floor(cyclesPerPackage + 1e-9)));
  m_output = std::move(recipe);
  return send(*rtde::encodeSetupOutputsReply(m_version, {1, types}));
}

RtdeSession::End RtdeSession::onSetupInputs(const rtde::Package& pkg) {
  auto names = rtde::decodeSetupInputs(pkg.payload);
  if (!names) return malformed(names.error().message);
  if (names->empty() || pkg.payload.size() > rtde::kMaxNameListBytes) {
    return refuse(PackageType::SetupInputs, "RTDE: input recipe empty or over 2048 bytes of names", {});
  }
  if (m_lastInputId == 255) return refuse(PackageType::SetupInputs, "RTDE: no input recipe ids left", {});
  InputRecipe recipe;
  std::vector<std::string> types;
  bool ok = true;
  for (const std::string& name : *names) {
    const rtde::Variable* var = rtde::findInput(name);
    ok = ok && var;
    types.emplace_back(var ? rtde::toString(var->type) : rtde::kNotFound);
    if (var) recipe.types.push_back(var->type);
  }
  if (ok) {
    const std::vector<bool> inUse = m_server.claimInputs(this, *names);
    for (std::size_t i = 0; i < inUse.size(); ++i) {
      if (inUse[i]) {
        types[i] = rtde::kInUse;
        ok = false;
      }
    }
  }
  if (!ok) return send(*rtde::encodeSetupInputsReply({0, types}));
  recipe.names = *names;
  const std::uint8_t id = ++m_lastInputId;
  m_inputs[id] = std::move(recipe);
  return send(*rtde::encodeSetupInputsReply({id, types}));
}

RtdeSession::End RtdeSession::onData(const rtde::Package& pkg) {
  if (pkg.payload.empty()) return malformed("input data package without recipe id");
  auto it = m_inputs.find(pkg.payload[0]);
  if (it == m_inputs.end()) return malformed("input data package for unknown recipe " + std::to_string(pkg.payload[0]));
  auto data = rtde::decodeDataPackage(pkg.payload, true, it->second.types);
  if (!data) return malformed(data.error().message);
  m_server.io.applyInputs(it->second.names, data->values);
  m_server.count(&RtdeServerStats::inputPackages);
  return End::None;
}

RtdeSession::End RtdeSession::malformed(const std::string& why) {
  // Best effort: tell the client why before closing.
  rtde::TextMessage m{("RTDE: closing connection, malformed package: " + why).substr(0, 255), "Controller",
                      rtde::MessageLevel::Error};
  if (auto bytes = rtde::encodeTextMessage(m_version, m)) {
    (void)m_socket.sendAll(bytes->data(), bytes->size(), std::chrono::milliseconds(50));
  }
  return End::Malformed;
}

RtdeSession::End RtdeSession::refuse(PackageType type, const std::string& why, std::vector<std::string> types) {
  if (End e = sendMessage(why, rtde::MessageLevel::Error); e != End::None) return e;
  auto reply = type == PackageType::SetupInputs ? rtde::encodeSetupInputsReply({0, std::move(types)})
                                                : rtde::encodeSetupOutputsReply(m_version, {0, std::move(types)});
  return send(*reply);
}

RtdeSession::End RtdeSession::send(const std::vector<std::uint8_t>& bytes) {
  auto sent = m_socket.sendAll(bytes.data(), bytes.size(), m_server.params.sendTimeout);
  if (sent) return End::None;
  return sent.error().code == ErrorCode::NotFound ? End::Slow : End::ByPeer;  // NotFound: send timed out
}

RtdeSession::End RtdeSession::sendMessage(const std::string& text, rtde::MessageLevel level) {
  auto bytes = rtde::encodeTextMessage(m_version, {text.substr(0, 255), "Controller", level});
  return bytes ? send(*bytes) : End::None;
}

RtdeSession::End RtdeSession::flushOutbox() {
  std::vector<rtde::TextMessage> out;
  {
    std::lock_guard lock(m_outboxMutex);
    out.swap(m_outbox);
  }
  for (const auto& m : out) {
    auto bytes = rtde::encodeTextMessage(
        m_version, {m.message.substr(0, 255), m.source.empty() ? "Controller" : m.source.substr(0, 255), m.level});
    if (!bytes) continue;
    if (End e = send(*bytes); e != End::None) return e;
  }
  return End::None;
}

}  // namespace skinlaser::sim
