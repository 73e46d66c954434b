// devices::makeThisThreadRealtime: each call runs on a thread of its own so the test runner's scheduling
// is never changed. devices::PriorityInheritanceMutex: an ordinary thread holding it runs at the priority
// of the real-time thread waiting for it.
#include "devices/realtime_thread.hpp"

#include <gtest/gtest.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "devices/priority_inheritance_mutex.hpp"

using namespace skinlaser;

namespace {

template <class F>
auto onOwnThread(F f) {
  decltype(f()) result{};
  std::thread t([&] { result = f(); });
  t.join();
  return result;
}

}  // namespace

TEST(RealtimeThread, ZeroLeavesTheThreadAsItWas) {
  const auto [ok, before, after] = onOwnThread([] {
    const std::string b = devices::describeThisThreadScheduling();
    const bool r = devices::makeThisThreadRealtime(0).has_value();
    return std::tuple{r, b, devices::describeThisThreadScheduling()};
  });
  EXPECT_TRUE(ok);
  EXPECT_EQ(before, "normal");
  EXPECT_EQ(after, "normal");
}

TEST(RealtimeThread, APriorityOutsideOneTo99IsRefusedAndChangesNothing) {
  for (int priority : {-1, 100}) {
    const auto [code, after] = onOwnThread([priority] {
      const auto r = devices::makeThisThreadRealtime(priority);
      return std::pair{r ? ErrorCode::Unsupported : r.error().code, devices::describeThisThreadScheduling()};
    });
    EXPECT_EQ(code, ErrorCode::InvalidArgument) << priority;
    EXPECT_EQ(after, "normal") << priority;
  }
}

TEST(RealtimeThread, EitherTheThreadRunsUnderSchedFifoOrItSaysWhyNot) {
  const auto [ok, message, after] = onOwnThread([] {
    const auto r = devices::makeThisThreadRealtime(10);
    return std::tuple{r.has_value(), r ? std::string() : r.error().message, devices::describeThisThreadScheduling()};
  });
  if (ok) {
    EXPECT_EQ(after, "SCHED_FIFO 10");
  } else {
    EXPECT_NE(message.find("SCHED_FIFO 10 refused"), std::string::npos) << message;
    EXPECT_EQ(after, "normal");
  }
}

namespace {

/// The kernel's current priority of a thread of this process (field 18 of /proc/self/task/TID/stat):
/// 20 for an ordinary thread at nice 0, -1 - p for SCHED_FIFO p (also while boosted by a waiter).
int kernelPriority(pid_t tid) {
  std::ifstream in("/proc/self/task/" + std::to_string(tid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
  std::string field;
  for (int k = 3; k <= 18 && fields >> field; ++k) {
  }
  return std::stoi(field);
}

/// Holds `mutex` on an ordinary thread while a SCHED_FIFO 30 thread waits for it; returns the holder's
/// kernel priority seen while the waiter waits (before: as it was), or nothing when SCHED_FIFO is refused.
template <class Mutex>
std::optional<std::pair<int, int>> holderPriorityWhileAWaiterWaits() {
  Mutex mutex;
  std::atomic<pid_t> holderTid{0};
  std::atomic<bool> release{false}, waiting{false}, refused{false};
  std::thread holder([&] {
    std::lock_guard lock(mutex);
    holderTid = static_cast<pid_t>(::syscall(SYS_gettid));
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  while (holderTid == 0) std::this_thread::yield();
  const int before = kernelPriority(holderTid);
  std::thread waiter([&] {
    if (!devices::makeThisThreadRealtime(30)) {
      refused = true;
      return;
    }
    waiting = true;
    std::lock_guard lock(mutex);
  });
  // The waiter blocks within microseconds of saying so; the boost is in place once it does. A hang guard.
  int during = before;
  for (int k = 0; k < 2000 && !refused; ++k) {
    if (waiting && (during = kernelPriority(holderTid)) < 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  release = true;
  holder.join();
  waiter.join();
  if (refused) return std::nullopt;
  return std::pair{before, during};
}

}  // namespace

TEST(PriorityInheritanceMutex, AnOrdinaryHolderRunsAtTheWaitingRealtimeThreadsPriority) {
  const auto inherited = holderPriorityWhileAWaiterWaits<devices::PriorityInheritanceMutex>();
  if (!inherited) GTEST_SKIP() << "SCHED_FIFO refused here";
  EXPECT_GE(inherited->first, 0);     // an ordinary thread (20 at nice 0)
  EXPECT_EQ(inherited->second, -31);  // SCHED_FIFO 30, inherited
  // A plain mutex leaves the holder where it was (the inversion the class is for).
  const auto plain = holderPriorityWhileAWaiterWaits<std::mutex>();
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->second, plain->first);
}
