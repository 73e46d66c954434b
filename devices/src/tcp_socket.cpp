#include "devices/tcp_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace skinlaser::devices {

namespace {
std::string sysError(const std::string& what) {
  return what + ": " + std::strerror(errno);
}
}  // namespace

TcpSocket::~TcpSocket() {
  close();
}

TcpSocket& TcpSocket::operator=(TcpSocket&& other) noexcept {
  if (this != &other) {
    close();
    m_fd = other.m_fd;
    other.m_fd = -1;
  }
  return *this;
}

void TcpSocket::close() {
  if (m_fd >= 0) {
    ::close(m_fd);
    m_fd = -1;
  }
}

Expected<TcpSocket> TcpSocket::connect(const std::string& host, std::uint16_t port, std::chrono::milliseconds timeout) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string portStr = std::to_string(port);
  if (int rc = ::getaddrinfo(host.c_str(), portStr.c_str(), &hints, &res); rc != 0 || !res) {
    return makeError(ErrorCode::Io, "cannot resolve " + host + ": " + gai_strerror(rc));
  }
  int fd = ::socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    ::freeaddrinfo(res);
    return makeError(ErrorCode::Io, sysError("socket"));
  }
  TcpSocket sock(fd);
  int rc = ::connect(fd, res->ai_addr, res->ai_addrlen);
  ::freeaddrinfo(res);
  const std::string where = host + ":" + portStr;
  if (rc < 0 && errno != EINPROGRESS) return makeError(ErrorCode::Io, sysError("connect to " + where));
  if (rc < 0) {
    auto ready = sock.waitFor(POLLOUT, timeout);
    if (!ready) return makeError(ErrorCode::Io, "connect to " + where + ": timed out");
    int err = 0;
    socklen_t len = sizeof(err);
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) return makeError(ErrorCode::Io, "connect to " + where + ": " + std::strerror(err));
  }
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return sock;
}

Expected<void> TcpSocket::waitFor(short events, std::chrono::milliseconds timeout) {
  pollfd p{m_fd, events, 0};
  for (;;) {
    int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0) return makeError(ErrorCode::Io, sysError("poll"));
    if (rc == 0) return makeError(ErrorCode::NotFound, "timed out");
    return {};
  }
}

Expected<void> TcpSocket::sendAll(const void* data, std::size_t size, std::chrono::milliseconds timeout) {
  if (m_fd < 0) return makeError(ErrorCode::Io, "socket is closed");
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    ssize_t n = ::send(m_fd, p, size, MSG_NOSIGNAL);
    if (n > 0) {
      p += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (auto w = waitFor(POLLOUT, timeout); !w) return makeError(ErrorCode::NotFound, "send timed out");
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return makeError(ErrorCode::Io, sysError("send"));
  }
  return {};
}

Expected<void> TcpSocket::recvExact(void* data, std::size_t size, std::chrono::milliseconds timeout) {
  if (m_fd < 0) return makeError(ErrorCode::Io, "socket is closed");
  auto* p = static_cast<std::uint8_t*>(data);
  while (size > 0) {
    ssize_t n = ::recv(m_fd, p, size, 0);
    if (n > 0) {
      p += n;
      size -= static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) return makeError(ErrorCode::Io, "connection closed by peer");
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      if (auto w = waitFor(POLLIN, timeout); !w) return makeError(w.error().code, "receive timed out");
      continue;
    }
    if (errno == EINTR) continue;
    return makeError(ErrorCode::Io, sysError("recv"));
  }
  return {};
}

Expected<std::string> TcpSocket::recvLine(std::chrono::milliseconds timeout, std::size_t maxLength) {
  std::string line;
  for (;;) {
    char c = 0;
    if (auto r = recvExact(&c, 1, timeout); !r) return tl::unexpected(r.error());
    if (c == '\n') break;
    line.push_back(c);
    if (line.size() > maxLength) return makeError(ErrorCode::FileCorrupt, "line too long");
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

TcpListener& TcpListener::operator=(TcpListener&& other) noexcept {
  if (this != &other) {
    if (m_fd >= 0) ::close(m_fd);
    m_fd = other.m_fd;
    m_port = other.m_port;
    other.m_fd = -1;
  }
  return *this;
}

TcpListener::~TcpListener() {
  if (m_fd >= 0) ::close(m_fd);
}

Expected<TcpListener> TcpListener::listen(const std::string& host, std::uint16_t port, int backlog) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return makeError(ErrorCode::Io, sysError("socket"));
  int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    ::close(fd);
    return makeError(ErrorCode::InvalidArgument, "not an IPv4 address: " + host);
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0 || ::listen(fd, backlog) < 0) {
    auto e = makeError(ErrorCode::Io, sysError("listen on " + host + ":" + std::to_string(port)));
    ::close(fd);
    return e;
  }
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  TcpListener l;
  l.m_fd = fd;
  l.m_port = ntohs(addr.sin_port);
  return l;
}

Expected<TcpSocket> TcpListener::accept(std::chrono::milliseconds timeout) {
  pollfd p{m_fd, POLLIN, 0};
  int rc = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (rc == 0) return makeError(ErrorCode::NotFound, "accept timed out");
  if (rc < 0) return makeError(ErrorCode::Io, sysError("poll"));
  int fd = ::accept4(m_fd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return makeError(ErrorCode::Io, sysError("accept"));
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return TcpSocket(fd);
}

}  // namespace skinlaser::devices
