// devices::makeThisThreadRealtime: each call runs on a thread of its own so the test runner's scheduling
// is never changed.
#include "devices/realtime_thread.hpp"

#include <gtest/gtest.h>

#include <thread>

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
