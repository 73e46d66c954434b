#pragma once
// A straight test path for the robot driver: 0.15 m along the base's y axis at 40 mm/s with the tool's z
// axis (the beam) along +x, towards the simulated face at x = 0.6 m: the orientation the tool has over a
// face normal that points back at the robot. Streaming it with servoL and scoring what the robot did.
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "devices/realtime_thread.hpp"
#include "devices/ur_robot.hpp"

namespace skinlaser::test {

inline constexpr double kLineLength = 0.15;  // m
inline constexpr double kLineSpeed = 0.04;   // m/s
inline const Eigen::Vector3d kLineDirection(0, 1, 0);

inline Pose lineStart() {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, 1);
  R.col(1) = Eigen::Vector3d(0, -1, 0);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  return makePose(R, {0.40, -kLineLength / 2, 0.30});
}

inline Pose lineEnd() {
  Pose T = lineStart();
  T.translation() += kLineLength * kLineDirection;
  return T;
}

struct LineScore {
  double maxCrossTrack = 0;  ///< m, largest distance from the line
  double rmsCrossTrack = 0;  ///< m
  double maxAngle = 0;       ///< rad, orientation error against the start orientation
  double midSpeed = 0;       ///< m/s, mean along-line speed over the middle third
  double meanLag = 0;        ///< m, along-line distance behind the commanded target over the middle third
  std::size_t samples = 0;
};

/// Scores robot states against the line. `commandStart` is the controller time at which the target
/// left the start (for the lag; negative: not computed).
inline LineScore scoreLine(const std::vector<devices::UrRobotState>& history, double commandStart = -1) {
  LineScore out;
  const Pose start = lineStart();
  double t0 = -1, t1 = -1, s0 = 0, s1 = 0, sumSq = 0, lagSum = 0;
  std::size_t lagCount = 0;
  for (const devices::UrRobotState& s : history) {
    const Eigen::Vector3d d = s.T_B_E.translation() - start.translation();
    const double along = d.dot(kLineDirection);
    const double cross = (d - along * kLineDirection).norm();
    out.maxCrossTrack = std::max(out.maxCrossTrack, cross);
    sumSq += cross * cross;
    out.maxAngle = std::max(out.maxAngle, rotationAngleBetween(s.T_B_E, start));
    if (t0 < 0 && along >= kLineLength / 3) t0 = s.controllerTime, s0 = along;
    if (t1 < 0 && along >= 2 * kLineLength / 3) t1 = s.controllerTime, s1 = along;
    if (commandStart >= 0 && along >= kLineLength / 3 && along <= 2 * kLineLength / 3) {
      lagSum += kLineSpeed * (s.controllerTime - commandStart) - along;
      ++lagCount;
    }
    ++out.samples;
  }
  if (out.samples) out.rmsCrossTrack = std::sqrt(sumSq / static_cast<double>(out.samples));
  if (t0 >= 0 && t1 > t0) out.midSpeed = (s1 - s0) / (t1 - t0);
  if (lagCount) out.meanLag = lagSum / static_cast<double>(lagCount);
  return out;
}

/// Streams the line with servoL at `rate` Hz (the target runs on the host clock), then holds the end for
/// `hold` seconds. Stops early when `stop` becomes true; a failed servoL is returned.
/// While it lives, the calling thread runs under SCHED_FIFO where the process may, as a host that streams
/// servo targets runs (and as the simulated controller's real-time threads run): a stall of a normal thread
/// on a busy machine sends a burst of targets after it, which the robot follows at a speed the path never
/// asked for. Afterwards the thread's scheduling is restored.
class RealtimeWhileStreaming {
 public:
  RealtimeWhileStreaming() {
    m_saved = pthread_getschedparam(pthread_self(), &m_policy, &m_param) == 0;
    (void)devices::makeThisThreadRealtime(70);
  }
  ~RealtimeWhileStreaming() {
    if (m_saved) pthread_setschedparam(pthread_self(), m_policy, &m_param);
  }
  RealtimeWhileStreaming(const RealtimeWhileStreaming&) = delete;
  RealtimeWhileStreaming& operator=(const RealtimeWhileStreaming&) = delete;

 private:
  bool m_saved = false;
  int m_policy = SCHED_OTHER;
  sched_param m_param{};
};

inline Expected<void> streamLine(devices::UrRobot& robot, double rate, double hold,
                                 const std::atomic<bool>* stop = nullptr) {
  const RealtimeWhileStreaming realtime;
  const Pose start = lineStart();
  const double period = 1.0 / rate;
  const auto t0 = std::chrono::steady_clock::now();
  const double total = kLineLength / kLineSpeed + hold;
  for (int k = 0;; ++k) {
    const double t = k * period;
    if (t > total || (stop && *stop)) break;
    Pose target = start;
    target.translation() += std::min(kLineSpeed * t, kLineLength) * kLineDirection;
    if (auto r = robot.servoL(target, period, 0.1, 300); !r) return r;
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(t + period)));
  }
  return {};
}

}  // namespace skinlaser::test
