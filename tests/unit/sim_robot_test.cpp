// The simulated UR5 controller, stepped by hand (no threads): power and modes, movej, movel, servol.
// Safety (protective stops, watchdog), speedl/stopl, the slider and I/O: sim_robot_safety_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

#include "sim_robot_rig.hpp"

namespace skinlaser::sim {
namespace {

using namespace test;

TEST(SimRobot, PowerOnThenBrakeReleaseThenRunning) {
  SimRobot robot;  // POWER_OFF by default
  RobotSnapshot s = robot.snapshot();
  EXPECT_EQ(s.robotMode, RobotMode::PowerOff);
  EXPECT_EQ(s.robotStatusBits & 1u, 0u);
  EXPECT_FALSE(robot.brakeRelease().has_value());
  robot.setProgramRunning(true);  // refused while powered off
  EXPECT_FALSE(robot.snapshot().programRunning);

  ASSERT_TRUE(robot.powerOn().has_value());
  EXPECT_EQ(robot.snapshot().robotMode, RobotMode::PowerOn);
  const int cycles = static_cast<int>(std::lround(0.5 / robot.controlPeriod()));
  for (int i = 0; i < cycles - 1; ++i) robot.step();
  EXPECT_EQ(robot.snapshot().robotMode, RobotMode::PowerOn);
  robot.step();
  EXPECT_EQ(robot.snapshot().robotMode, RobotMode::Idle);
  EXPECT_EQ(robot.snapshot().robotStatusBits & 1u, 1u);

  ASSERT_TRUE(robot.brakeRelease().has_value());
  for (int i = 0; i < cycles - 1; ++i) robot.step();
  EXPECT_EQ(robot.snapshot().robotMode, RobotMode::Idle);
  robot.step();
  s = robot.snapshot();
  EXPECT_EQ(s.robotMode, RobotMode::Running);
  EXPECT_EQ(s.seq, static_cast<std::uint64_t>(2 * cycles));
  EXPECT_DOUBLE_EQ(s.time, 2 * cycles * robot.controlPeriod());

  EXPECT_FALSE(robot.moveJ(s.q, 1.0, 1.0).has_value()) << "no program running yet";
  robot.setProgramRunning(true);
  s = robot.snapshot();
  EXPECT_TRUE(s.programRunning);
  EXPECT_EQ(s.runtimeState, RuntimeState::Playing);
  EXPECT_EQ(s.robotStatusBits & 3u, 3u);

  ASSERT_TRUE(robot.powerOff().has_value());
  s = robot.snapshot();
  EXPECT_EQ(s.robotMode, RobotMode::PowerOff);
  EXPECT_FALSE(s.programRunning);
  EXPECT_EQ(s.runtimeState, RuntimeState::Stopped);
}

TEST(SimRobot, SnapshotSequenceAndTimeAdvanceOnePeriodPerStep) {
  Rig rig(runningParams(125.0));
  EXPECT_DOUBLE_EQ(rig.robot.controlPeriod(), 0.008);
  for (std::uint64_t k = 1; k <= 300; ++k) {
    const RobotSnapshot s = rig.step();
    ASSERT_EQ(s.seq, k);
    ASSERT_NEAR(s.time, 0.008 * static_cast<double>(k), 1e-12);
  }
}

TEST(SimRobot, MoveJReachesTargetWithinSpeedAndAccelerationLimits) {
  Rig rig;
  const Joints start = rig.robot.snapshot().q;
  Joints target = start;
  target[0] += 1.2;
  target[1] -= 0.4;
  target[4] += 0.8;
  const double v = 1.0, a = 2.0;
  ASSERT_TRUE(rig.robot.moveJ(target, v, a).has_value());
  EXPECT_FALSE(rig.robot.snapshot().steady);
  double peak = 0;
  const int n = rig.stepUntil([](const RobotSnapshot& s) { return s.steady; }, 5000,
                              [&](const RobotSnapshot& s) {
                                expectWithinJointLimits(s, v, a, "movej");
                                peak = std::max(peak, std::abs(s.qd[0]));
                                // A straight line in joint space: every joint at the same fraction of its way.
                                const double f = (s.q[0] - start[0]) / 1.2;
                                EXPECT_NEAR((s.q[1] - start[1]) / -0.4, f, 1e-9);
                              });
  ASSERT_GT(n, 0);
  const RobotSnapshot s = rig.robot.snapshot();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(s.q[i], target[i], 1e-12);
  EXPECT_NEAR(peak, v, 1e-9);
  // Trapezoid: 1.2 rad at 1 rad/s, 2 rad/s^2 -> 0.5 s ramps + 0.7 s cruise = 1.7 s.
  EXPECT_NEAR(n * rig.robot.controlPeriod(), 1.7, 0.01);
}

TEST(SimRobot, MoveJAboveTheJointLimitsIsClampedToThem) {
  Rig rig;
  Joints target = rig.robot.snapshot().q;
  target[0] += 3.0;
  ASSERT_TRUE(rig.robot.moveJ(target, 10.0, 100.0).has_value());
  ASSERT_GT(rig.stepUntil([](const RobotSnapshot& s) { return s.steady; }, 5000,
                          [&](const RobotSnapshot& s) { expectWithinJointLimits(s, kPi, 15.0, "clamped movej"); }),
            0);
  EXPECT_NEAR(rig.robot.snapshot().q[0], target[0], 1e-12);
}

TEST(SimRobot, MoveLKeepsAStraightLineAndEndsOnTarget) {
  Rig rig;
  const Pose start = rig.robot.snapshot().tcp;
  Pose target = start;
  target.translation() += Eigen::Vector3d(0.12, 0.05, -0.08);
  target.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * start.linear();
  const double v = 0.1, a = 0.5;
  ASSERT_TRUE(rig.robot.moveL(target, v, a).has_value());
  double worst = 0, peak = 0, prevSpeed = 0, worstAccel = 0;
  const int n = rig.stepUntil(
      [](const RobotSnapshot& s) { return s.steady; }, 10000,
      [&](const RobotSnapshot& s) {
        expectWithinJointLimits(s, kPi, 15.0, "movel");
        worst = std::max(worst, lineDistance(s.tcp.translation(), start.translation(), target.translation()));
        peak = std::max(peak, linearSpeed(s));
        worstAccel = std::max(worstAccel, std::abs(linearSpeed(s) - prevSpeed) / rig.robot.controlPeriod());
        prevSpeed = linearSpeed(s);
      });
  ASSERT_GT(n, 0);
  const RobotSnapshot s = rig.robot.snapshot();
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT((s.tcp.translation() - target.translation()).norm(), 1e-9);
  EXPECT_LT(rotationAngleBetween(s.tcp, target), 1e-9);
  EXPECT_NEAR(peak, v, 2e-3);  // sampled TCP speed from the joint speeds of a 2 ms step
  EXPECT_LT(peak, v * 1.01);
  EXPECT_LT(worstAccel, a * 1.05);
  std::printf("movel: max deviation from the line %.3g m, final error %.3g m, peak speed %.5f m/s\n", worst,
              (s.tcp.translation() - target.translation()).norm(), peak);
}

struct ServoResult {
  double pathError = 0, targetError = 0, angleError = 0;  ///< steady state (after 0.5 s)
  double transientTargetError = 0;                        ///< first 0.5 s
};

ServoResult streamServoLine(double rate, double lookahead, double gain) {
  Rig rig(runningParams(rate));
  const double dt = rig.robot.controlPeriod(), speed = 0.04, length = 0.15;
  const Eigen::Vector3d a = kDown.translation(), u(1, 0, 0), b = a + length * u;
  const int n = static_cast<int>(std::lround(length / speed / dt));
  ServoResult r;
  Pose target = kDown;
  for (int k = 1; k <= n; ++k) {
    target.translation() = a + speed * k * dt * u;
    EXPECT_TRUE(rig.robot.servoL(target, dt, lookahead, gain).has_value());
    const RobotSnapshot s = rig.step();
    EXPECT_NO_FATAL_FAILURE(expectWithinJointLimits(s, kPi, 15.0, "servol"));
    if (k * dt < 0.5) {  // transient: the tracker picks up the target velocity
      r.transientTargetError = std::max(r.transientTargetError, (s.tcp.translation() - target.translation()).norm());
      continue;
    }
    r.pathError = std::max(r.pathError, lineDistance(s.tcp.translation(), a, b));
    r.targetError = std::max(r.targetError, (s.tcp.translation() - target.translation()).norm());
    r.angleError = std::max(r.angleError, rotationAngleBetween(s.tcp, kDown));
  }
  EXPECT_EQ(rig.robot.snapshot().safetyMode, SafetyMode::Normal);
  // Targets stop: the servo holds the last one and comes to rest on it.
  EXPECT_GT(rig.stepUntil([](const RobotSnapshot& s) { return s.steady; }, static_cast<int>(5 / dt)), 0);
  EXPECT_LT((rig.robot.snapshot().tcp.translation() - target.translation()).norm(), 1e-8);
  return r;
}

TEST(SimRobot, ServoLFollowsA40MmPerSecondLineWithinATenthOfAMillimetre) {
  struct Case {
    double rate, lookahead, gain;
  };
  for (const Case c : {Case{500, 0.1, 300}, Case{500, 0.03, 2000}, Case{125, 0.1, 300}}) {
    const ServoResult r = streamServoLine(c.rate, c.lookahead, c.gain);
    EXPECT_LT(r.pathError, 1e-4) << c.rate << " Hz";
    EXPECT_LT(r.targetError, 1e-4) << c.rate << " Hz";
    EXPECT_LT(r.angleError, 1e-4) << c.rate << " Hz";
    EXPECT_LT(r.transientTargetError, 1e-3) << c.rate << " Hz";
    std::printf(
        "servol 40 mm/s at %.0f Hz, lookahead %.2f s, gain %.0f: path error %.3g m, error to the "
        "current target %.3g m, orientation error %.3g rad (transient: %.3g m to the target)\n",
        c.rate, c.lookahead, c.gain, r.pathError, r.targetError, r.angleError, r.transientTargetError);
  }
}

// A host that stalls (a machine busy elsewhere) and then streams on: its next target lies 4 mm ahead, to be
// reached in one 8 ms servo period. The joints need different accelerations to get there; the tracker
// limits them together, so the tool catches up along the line rather than cutting a corner off it.
TEST(SimRobot, ServoLCatchingUpAfterAStalledHostStaysOnTheLine) {
  const double rate = 500.0, period = 0.008, speed = 0.04, length = 0.15;
  const int stepsPerTarget = static_cast<int>(std::lround(period * rate));
  for (const Eigen::Vector3d& u : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)}) {
    Rig line(runningParams(rate));
    const Eigen::Vector3d a = kDown.translation(), b = a + length * u;
    double worst = 0;
    Pose target = kDown;
    const int n = static_cast<int>(std::lround(length / speed / period));
    for (int k = 1; k <= n; ++k) {
      const double t = k * period;
      if (t > 1.0 && t <= 1.1) {  // the host sends nothing for 100 ms; the controller runs on
        line.step(stepsPerTarget);
        continue;
      }
      target.translation() = a + speed * t * u;
      ASSERT_TRUE(line.robot.servoL(target, period, 0.1, 300).has_value()) << "t = " << t;
      for (int i = 0; i < stepsPerTarget; ++i) {
        const RobotSnapshot s = line.step();
        ASSERT_NO_FATAL_FAILURE(expectWithinJointLimits(s, kPi, 15.0, "servol after a stall"));
        worst = std::max(worst, lineDistance(s.tcp.translation(), a, b));
      }
    }
    EXPECT_EQ(line.robot.snapshot().safetyMode, SafetyMode::Normal);
    EXPECT_LT(worst, 1e-4) << "line along " << u.transpose();
    std::printf("servol with a 100 ms host stall, line along (%g %g %g): max distance from the line %.3g m\n", u.x(),
                u.y(), u.z(), worst);
  }
}

}  // namespace
}  // namespace skinlaser::sim
