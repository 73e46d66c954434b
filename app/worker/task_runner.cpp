#include "worker/task_runner.hpp"

#include <exception>

namespace skinlaser::app {

namespace {
constexpr std::size_t kKeptLines = 200;
}  // namespace

TaskRunner::~TaskRunner() {
  cancel();
  join();
}

bool TaskRunner::start(std::string name, Body body) {
  {
    std::lock_guard lock(m_mutex);
    if (m_status.running) return false;
  }
  join();  // the previous task's thread has ended its body; reap it
  std::lock_guard lock(m_mutex);
  m_cancel.store(false);
  const std::uint64_t generation = m_status.generation + 1;
  m_status = Status{};
  m_status.name = std::move(name);
  m_status.running = true;
  m_status.generation = generation;
  m_thread = std::thread([this, body = std::move(body)] {
    auto progress = [this](const std::string& line) {
      std::lock_guard held(m_mutex);
      m_status.lines.push_back(line);
      if (m_status.lines.size() > kKeptLines) m_status.lines.erase(m_status.lines.begin());
    };
    Expected<void> result;
    try {
      result = body(progress, m_cancel);
    } catch (const std::exception& e) {
      result = makeError(ErrorCode::InvalidArgument, std::string("unexpected error: ") + e.what());
    } catch (...) {
      result = makeError(ErrorCode::InvalidArgument, "unexpected error");
    }
    std::lock_guard held(m_mutex);
    m_status.running = false;
    m_status.finished = true;
    if (!result) {
      m_status.failed = true;
      m_status.error = result.error().message;
      m_status.cancelled = result.error().code == ErrorCode::Cancelled;
    }
  });
  return true;
}

void TaskRunner::cancel() {
  m_cancel.store(true);
}

void TaskRunner::wait() {
  join();
}

void TaskRunner::join() {
  if (m_thread.joinable()) m_thread.join();
}

TaskRunner::Status TaskRunner::status() const {
  std::lock_guard lock(m_mutex);
  return m_status;
}

}  // namespace skinlaser::app
