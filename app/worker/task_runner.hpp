#pragma once
// Runs one long task of the worker layer at a time on its own thread (scan, reconstruction, segmentation,
// planning), with progress lines and cancel. The UI starts a task and reads its status once per frame; it
// never waits on the task. A task's result reaches the UI through what the task's body writes into state
// it owns (read after status().finished); no exception leaves the task's thread (one becomes its error).
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/error.hpp"

namespace skinlaser::app {

class TaskRunner {
 public:
  using Progress = std::function<void(const std::string& line)>;
  using Body = std::function<Expected<void>(const Progress& progress, const std::atomic<bool>& cancel)>;

  struct Status {
    std::string name;  ///< of the last task started
    bool running = false;
    bool finished = false;           ///< the last task ended (ok or not)
    bool failed = false;             ///< it ended with an error (or was cancelled)
    bool cancelled = false;          ///< of those, it ended because it was asked to stop (ErrorCode::Cancelled)
    std::string error;               ///< its message
    std::vector<std::string> lines;  ///< its progress lines, oldest first (the last 200)
    std::uint64_t generation = 0;    ///< counts tasks started; a new value means a new task
  };

  TaskRunner() = default;
  TaskRunner(const TaskRunner&) = delete;
  TaskRunner& operator=(const TaskRunner&) = delete;
  /// Cancels a running task and waits for it to end.
  ~TaskRunner();

  /// Starts `body` on the worker thread; false (nothing started) while another task runs.
  bool start(std::string name, Body body);
  /// Asks the running task to stop (it polls the flag); returns at once.
  void cancel();
  /// Waits for the running task, if any, to end.
  void wait();
  Status status() const;

 private:
  void join();

  mutable std::mutex m_mutex;
  Status m_status;
  std::atomic<bool> m_cancel{false};
  std::thread m_thread;
};

}  // namespace skinlaser::app
