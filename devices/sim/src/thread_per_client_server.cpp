#include "sim/thread_per_client_server.hpp"

namespace skinlaser::sim {

ThreadPerClientServer::~ThreadPerClientServer() {
  stop();
}

void ThreadPerClientServer::start(devices::TcpListener listener, Serve serve, Options options) {
  m_listener = std::move(listener);
  m_port = m_listener.port();
  m_serve = std::move(serve);
  m_options = std::move(options);
  m_acceptThread = std::thread([this] { acceptLoop(); });
}

void ThreadPerClientServer::stop() {
  m_stop = true;
  if (m_acceptThread.joinable()) m_acceptThread.join();
  std::lock_guard lock(m_mutex);
  for (auto& c : m_clients) {
    if (c.thread.joinable()) c.thread.join();
  }
  m_clients.clear();
}

std::size_t ThreadPerClientServer::clientCount() const {
  std::lock_guard lock(m_mutex);
  std::size_t n = 0;
  for (const auto& c : m_clients) n += c.finished ? 0 : 1;
  return n;
}

std::size_t ThreadPerClientServer::threadCount() const {
  std::lock_guard lock(m_mutex);
  return m_clients.size();
}

void ThreadPerClientServer::reapFinished() {
  std::lock_guard lock(m_mutex);
  for (auto it = m_clients.begin(); it != m_clients.end();) {
    if (it->finished) {
      if (it->thread.joinable()) it->thread.join();
      it = m_clients.erase(it);
    } else {
      ++it;
    }
  }
}

void ThreadPerClientServer::acceptLoop() {
  while (!m_stop) {
    auto socket = m_listener.accept(m_options.acceptPoll);
    reapFinished();
    if (!socket) continue;  // timeout (or a transient accept error): look at the stop flag again
    if (m_options.admit && !m_options.admit(*socket, clientCount())) continue;  // the socket closes here
    std::lock_guard lock(m_mutex);
    Client& client = m_clients.emplace_back();
    client.thread = std::thread([this, &client, s = std::move(*socket)]() mutable {
      m_serve(std::move(s));
      client.finished = true;
    });
  }
}

}  // namespace skinlaser::sim
