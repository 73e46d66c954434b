// SCHED_FIFO for the calling thread through pthread_setschedparam.
#include "devices/realtime_thread.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace skinlaser::devices {

Expected<void> makeThisThreadRealtime(int priority) {
  if (priority == 0) return {};
  if (priority < 1 || priority > kMaxRealtimePriority) {
    return makeError(ErrorCode::InvalidArgument,
                     "real-time priority must be 0 (off) or in [1, 99], got " + std::to_string(priority));
  }
  sched_param param{};
  param.sched_priority = priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
    return makeError(ErrorCode::Unsupported, "SCHED_FIFO " + std::to_string(priority) + " refused: " +
                                                 std::strerror(rc) + " (needs CAP_SYS_NICE or RLIMIT_RTPRIO)");
  }
  return {};
}

std::string describeThisThreadScheduling() {
  int policy = 0;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) != 0) return "unknown";
  if (policy == SCHED_FIFO) return "SCHED_FIFO " + std::to_string(param.sched_priority);
  if (policy == SCHED_RR) return "SCHED_RR " + std::to_string(param.sched_priority);
  return "normal";
}

std::string enterRealtime(int priority) {
  const auto realtime = makeThisThreadRealtime(priority);
  return describeThisThreadScheduling() + (realtime ? "" : " (" + realtime.error().message + ")");
}

}  // namespace skinlaser::devices
