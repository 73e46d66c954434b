#pragma once
// Polling helper for tests: waits until a condition holds, with a hang guard (never a timing assertion).
#include <chrono>
#include <thread>

namespace skinlaser::test {

/// Polls cond every 5 ms until it holds or the guard expires; returns its last value.
template <class F>
bool eventually(F&& cond, std::chrono::milliseconds guard = std::chrono::seconds(10)) {
  const auto end = std::chrono::steady_clock::now() + guard;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return cond();
}

}  // namespace skinlaser::test
