#include "devices/ur_primary_client.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

namespace skinlaser::devices::ur {

namespace {

constexpr std::chrono::milliseconds kReadSlice{50};  // stop-flag latency of the reader thread

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

bool isIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

}  // namespace

Expected<std::size_t> receiveAvailable(TcpSocket& socket, std::uint8_t* buffer, std::size_t capacity,
                                       std::chrono::milliseconds timeout) {
  if (!socket.isOpen()) return makeError(ErrorCode::Io, "socket is closed");
  pollfd p{socket.fd(), POLLIN, 0};
  for (;;) {
    const int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) return makeError(ErrorCode::Io, std::string("poll: ") + std::strerror(errno));
    if (rc == 0) return std::size_t{0};
    break;
  }
  for (;;) {
    const ssize_t n = ::recv(socket.fd(), buffer, capacity, 0);
    if (n > 0) return static_cast<std::size_t>(n);
    if (n == 0) return makeError(ErrorCode::Io, "connection closed by peer");
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
    return makeError(ErrorCode::Io, std::string("recv: ") + std::strerror(errno));
  }
}

Expected<std::string> checkScriptProgram(const std::string& program) {
  const auto lines = splitLines(program);
  if (lines.empty()) return makeError(ErrorCode::InvalidArgument, "URScript program is empty");
  const std::string& first = lines.front();
  const bool header = (first.rfind("def ", 0) == 0 || first.rfind("sec ", 0) == 0) && first.size() > 7 &&
                      first.compare(first.size() - 3, 3, "():") == 0;
  const std::string name = header ? first.substr(4, first.size() - 7) : std::string();
  if (!header || !isIdentifier(name)) {
    return makeError(
        ErrorCode::InvalidArgument,
        "URScript program line 1 must be `def <name>():` or `sec <name>():` in column 0, got '" + first + "'");
  }
  if (lines.size() < 2 || lines.back() != "end") {
    return makeError(ErrorCode::InvalidArgument, "URScript program '" + name +
                                                     "' must end with `end` in column 0 on its last line, got '" +
                                                     (lines.size() < 2 ? std::string() : lines.back()) + "'");
  }
  for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
    const std::string& line = lines[i];
    if (!line.empty() && line[0] != ' ' && line[0] != '\t') {
      return makeError(ErrorCode::InvalidArgument, "URScript program '" + name + "' line " + std::to_string(i + 1) +
                                                       " is not indented (a column-0 line would end the program): '" +
                                                       line + "'");
    }
  }
  return name;
}

Expected<std::unique_ptr<PrimaryClient>> PrimaryClient::connect(const std::string& host, std::uint16_t port,
                                                                const PrimaryClientOptions& options) {
  auto socket = TcpSocket::connect(host, port, options.connectTimeout);
  if (!socket) return tl::unexpected(socket.error());
  std::unique_ptr<PrimaryClient> client(new PrimaryClient(std::move(*socket), options));
  if (auto v = client->readVersion(); !v) {
    return makeError(v.error().code,
                     "primary interface " + host + ":" + std::to_string(port) + ": " + v.error().message);
  }
  client->m_thread = std::thread([c = client.get()] { c->readLoop(); });
  return client;
}

PrimaryClient::PrimaryClient(TcpSocket socket, PrimaryClientOptions options)
    : m_socket(std::move(socket)), m_options(options) {}

PrimaryClient::~PrimaryClient() {
  {
    std::lock_guard lock(m_mutex);
    m_stop = true;
  }
  if (m_thread.joinable()) m_thread.join();
}

Expected<void> PrimaryClient::readVersion() {
  const auto deadline = std::chrono::steady_clock::now() + m_options.versionTimeout;
  bool haveVersion = false;
  while (!haveVersion) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return makeError(ErrorCode::NotFound, "no VERSION message within the timeout");
    if (!pump(std::min(kReadSlice, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now)))) {
      return tl::unexpected(*lastError());
    }
    std::lock_guard lock(m_mutex);
    for (auto it = m_messages.begin(); it != m_messages.end(); ++it) {
      if (const auto* v = std::get_if<VersionMessage>(&it->message.body)) {
        m_version = *v;
        m_messages.erase(it);
        haveVersion = true;
        break;
      }
    }
  }
  return {};
}

bool PrimaryClient::pump(std::chrono::milliseconds timeout) {
  std::uint8_t buffer[8192];
  auto n = receiveAvailable(m_socket, buffer, sizeof(buffer), timeout);
  if (!n) {
    fail(n.error());
    return false;
  }
  m_framer.append(buffer, *n);
  for (;;) {
    auto bytes = m_framer.next();
    if (!bytes) {
      fail(bytes.error());
      return false;
    }
    if (!*bytes) return true;
    auto package = decodePackage(**bytes);
    if (!package) {
      fail(package.error());
      return false;
    }
    handlePackage(std::move(*package));
  }
}

void PrimaryClient::readLoop() {
  for (;;) {
    {
      std::lock_guard lock(m_mutex);
      if (m_stop) return;
    }
    if (!pump(kReadSlice)) return;
  }
}

void PrimaryClient::handlePackage(Package&& package) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(m_mutex);
  if (auto* state = std::get_if<RobotState>(&package)) {
    const std::uint64_t seq = m_latest ? m_latest->seq + 1 : 1;
    m_latest = PrimaryStateSample{seq, now, std::move(*state)};
  } else if (auto* message = std::get_if<RobotMessage>(&package)) {
    if (m_messages.size() >= m_options.messageQueueCapacity) {
      m_messages.pop_front();
      ++m_dropped;
    }
    m_messages.push_back(ReceivedMessage{m_messageSeq++, now, std::move(*message)});
  } else {
    return;  // package types this project does not read
  }
  m_changed.notify_all();
}

void PrimaryClient::fail(Error error) {
  std::lock_guard lock(m_mutex);
  if (m_connected) {
    m_connected = false;
    m_error = std::move(error);
  }
  m_changed.notify_all();
}

std::optional<PrimaryStateSample> PrimaryClient::latestState() const {
  std::lock_guard lock(m_mutex);
  return m_latest;
}

std::optional<PrimaryStateSample> PrimaryClient::waitForState(std::uint64_t afterSeq,
                                                              std::chrono::milliseconds timeout) const {
  std::unique_lock lock(m_mutex);
  m_changed.wait_for(lock, timeout, [&] { return !m_connected || (m_latest && m_latest->seq > afterSeq); });
  if (m_latest && m_latest->seq > afterSeq) return m_latest;
  return std::nullopt;
}

std::vector<ReceivedMessage> PrimaryClient::takeMessages() {
  std::lock_guard lock(m_mutex);
  std::vector<ReceivedMessage> out(std::make_move_iterator(m_messages.begin()),
                                   std::make_move_iterator(m_messages.end()));
  m_messages.clear();
  return out;
}

std::optional<ReceivedMessage> PrimaryClient::waitForMessage(std::chrono::milliseconds timeout) {
  std::unique_lock lock(m_mutex);
  m_changed.wait_for(lock, timeout, [&] { return !m_messages.empty() || !m_connected; });
  if (m_messages.empty()) return std::nullopt;
  ReceivedMessage m = std::move(m_messages.front());
  m_messages.pop_front();
  return m;
}

std::optional<ReceivedMessage> PrimaryClient::findMessage(const std::function<bool(const ReceivedMessage&)>& match,
                                                          std::chrono::steady_clock::time_point since,
                                                          std::chrono::milliseconds timeout) const {
  auto newest = [&]() -> const ReceivedMessage* {
    for (auto it = m_messages.rbegin(); it != m_messages.rend(); ++it) {
      if (it->receivedAt < since) break;
      if (match(*it)) return &*it;
    }
    return nullptr;
  };
  std::unique_lock lock(m_mutex);
  m_changed.wait_for(lock, timeout, [&] { return newest() != nullptr || !m_connected; });
  if (const ReceivedMessage* m = newest()) return *m;
  return std::nullopt;
}

std::uint64_t PrimaryClient::droppedMessages() const {
  std::lock_guard lock(m_mutex);
  return m_dropped;
}

bool PrimaryClient::isConnected() const {
  std::lock_guard lock(m_mutex);
  return m_connected;
}

std::optional<Error> PrimaryClient::lastError() const {
  std::lock_guard lock(m_mutex);
  return m_error;
}

Expected<void> PrimaryClient::sendText(const std::string& text) {
  if (!isConnected()) {
    auto e = lastError();
    return makeError(ErrorCode::Io, "primary interface is disconnected" + (e ? ": " + e->message : std::string()));
  }
  std::lock_guard lock(m_sendMutex);
  return m_socket.sendAll(text, m_options.sendTimeout);
}

Expected<void> PrimaryClient::sendScript(const std::string& program) {
  if (auto ok = checkScriptProgram(program); !ok) return tl::unexpected(ok.error());
  std::string text = program;
  if (text.back() != '\n') text.push_back('\n');
  return sendText(text);
}

Expected<void> PrimaryClient::sendCommand(const std::string& command) {
  if (command.empty() || command.find_first_of("\r\n") != std::string::npos) {
    return makeError(ErrorCode::InvalidArgument,
                     "a primary-interface command is one non-empty line, got '" + command + "'");
  }
  return sendText(command + "\n");
}

}  // namespace skinlaser::devices::ur
