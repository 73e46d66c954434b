#pragma once
// Real-time scheduling for the threads that keep the controller's watchdog fed and read its state (and,
// in the simulated cell, for the controller's own control loop, program and RTDE sessions). A UR
// controller stops the robot when the host's RTDE input pauses for longer than the watchdog period
// (100 ms at 10 Hz); on a busy host an ordinary thread can be left unscheduled for that long.
#include <string>

#include "pipeline/error.hpp"

namespace skinlaser::devices {

/// Highest priority accepted (SCHED_FIFO priorities are 1..99 on Linux).
inline constexpr int kMaxRealtimePriority = 99;

/// Puts the calling thread under SCHED_FIFO at `priority` (1..99). 0 leaves its scheduling alone and
/// succeeds. Fails with the reason (e.g. no CAP_SYS_NICE and no RLIMIT_RTPRIO) and leaves the thread as it was.
Expected<void> makeThisThreadRealtime(int priority);

/// "SCHED_FIFO 80", "normal", for messages.
std::string describeThisThreadScheduling();

/// What a real-time thread does first: makeThisThreadRealtime(priority), then says what it runs under,
/// with the reason when the priority was refused: "SCHED_FIFO 80", "normal (SCHED_FIFO 80 refused: ...)".
std::string enterRealtime(int priority);

}  // namespace skinlaser::devices
