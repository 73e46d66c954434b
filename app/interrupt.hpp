#pragma once
// Ctrl-C (SIGINT) and SIGTERM for the commands that drive the robot (`skinlaser scan`, `skinlaser demo`):
// the handler only raises a flag, which the running task polls; it then stops the robot and ends.
#include <signal.h>

#include <atomic>

namespace skinlaser::app {

/// Installs the handlers (restarting interrupted system calls) and returns the flag they raise.
inline const std::atomic<bool>& cancelOnInterrupt() {
  static std::atomic<bool> interrupted{false};
  struct sigaction action {};
  action.sa_handler = [](int) { interrupted.store(true); };
  action.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
  return interrupted;
}

}  // namespace skinlaser::app
