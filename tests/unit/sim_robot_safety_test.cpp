// The simulated UR5 controller, stepped by hand: protective stops, the RTDE watchdog, speedl/stopl, the
// speed slider, bad arguments and I/O bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "sim_robot_rig.hpp"

namespace skinlaser::sim {
namespace {

using namespace test;

bool isRest(const RobotSnapshot& s) {
  return s.steady;
}

TEST(SimRobot, UnreachableMoveLIsAProtectiveStopWithoutMotion) {
  Rig rig;
  const RobotSnapshot before = rig.robot.snapshot();
  Pose far = before.tcp;
  far.translation() = Eigen::Vector3d(1.5, 0.2, 0.4);
  const auto r = rig.robot.moveL(far, 0.1, 0.5);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Unreachable);
  EXPECT_NE(r.error().message.find("out of reach"), std::string::npos) << r.error().message;

  RobotSnapshot s = rig.step(100);
  EXPECT_EQ(s.safetyMode, SafetyMode::ProtectiveStop);
  EXPECT_NE(s.safetyStatusBits & (1u << 2), 0u);
  EXPECT_EQ(s.safetyStatusBits & 1u, 0u);
  EXPECT_FALSE(s.programRunning);
  EXPECT_EQ(s.runtimeState, RuntimeState::Paused);
  EXPECT_TRUE(rig.sawEvent(ControllerEvent::Kind::ProtectiveStop, "movel"));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.q[i], before.q[i]);

  // Nothing moves until the stop is unlocked (after UR's 5 s hold) and the program is played again.
  rig.robot.setProgramRunning(true);
  EXPECT_FALSE(rig.robot.snapshot().programRunning);
  EXPECT_FALSE(rig.robot.moveJ(before.q, 1, 1).has_value());
  const auto early = rig.robot.unlockProtectiveStop();
  ASSERT_FALSE(early.has_value());
  EXPECT_NE(early.error().message.find("5s"), std::string::npos) << early.error().message;
  rig.step(static_cast<int>(5.0 / rig.robot.controlPeriod()));
  ASSERT_TRUE(rig.robot.unlockProtectiveStop().has_value());
  s = rig.robot.snapshot();
  EXPECT_EQ(s.safetyMode, SafetyMode::Normal);
  EXPECT_EQ(s.safetyStatusBits, 1u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.q[i], before.q[i]);
  rig.robot.setProgramRunning(true);
  Pose near = before.tcp;
  near.translation().z() += 0.01;
  EXPECT_TRUE(rig.robot.moveL(near, 0.1, 0.5).has_value());
}

TEST(SimRobot, MoveLThroughTheBaseAxisStopsMidPathWithinLimits) {
  // The tool points down, so the wrist point has the TCP's x and y: y = 0 sweeps it through the base axis,
  // which the arm cannot reach (closer than d4 = 0.109 m).
  SimRobotParams p = runningParams();
  const Pose start = makePose(rotX(kPi), {0.35, 0.0, 0.3});
  p.home = ikNear(start, p.home);
  Rig rig(p);
  Pose end = start;
  end.translation().x() = -0.35;
  ASSERT_TRUE(rig.robot.moveL(end, 0.25, 1.0).has_value());
  int stoppedAt = -1, k = 0;
  const int n = rig.stepUntil([&](const RobotSnapshot& s) { return stoppedAt >= 0 && s.steady; }, 20000,
                              [&](const RobotSnapshot& s) {
                                ++k;
                                expectWithinJointLimits(s, kPi, 15.0, "movel through the axis");
                                if (stoppedAt < 0 && s.safetyMode == SafetyMode::ProtectiveStop) stoppedAt = k;
                              });
  ASSERT_GT(n, 0);
  ASSERT_GT(stoppedAt, 0);
  const RobotSnapshot s = rig.robot.snapshot();
  EXPECT_GT(s.tcp.translation().x(), 0.0);  // stopped before the axis
  EXPECT_TRUE(rig.sawEvent(ControllerEvent::Kind::ProtectiveStop));
  std::printf("movel through the base axis: protective stop at x = %.4f m (%s)\n", s.tcp.translation().x(),
              rig.events.empty() ? "" : rig.events.back().text.c_str());
}

TEST(SimRobot, ServoTargetTooFarForOneCycleIsAProtectiveStop) {
  Rig rig;
  Pose jump = rig.robot.snapshot().tcp;
  jump.translation().x() += 0.05;  // 5 cm in 2 ms
  const auto r = rig.robot.servoL(jump, rig.robot.controlPeriod(), 0.1, 300);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("speed limit"), std::string::npos) << r.error().message;
  EXPECT_EQ(rig.robot.snapshot().safetyMode, SafetyMode::ProtectiveStop);
}

TEST(SimRobot, BadArgumentsAreRefusedAndChangeNothing) {
  Rig rig;
  Pose nan = rig.robot.snapshot().tcp;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rig.robot.moveL(nan, 0.1, 0.5).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(rig.robot.moveL(rig.robot.snapshot().tcp, -1, 0.5).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(rig.robot.servoL(rig.robot.snapshot().tcp, 0.002, 0.5, 300).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(rig.robot.servoL(rig.robot.snapshot().tcp, 0.002, 0.1, 50).error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(rig.robot.speedL({0, 0, 0, 0, 0, 0}, 0, 0).error().code, ErrorCode::InvalidArgument);
  Joints q = rig.robot.snapshot().q;
  q[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(rig.robot.moveJ(q, 1, 1).error().code, ErrorCode::InvalidArgument);
  q[2] = 7.0;  // beyond 2 pi: a limit violation, not a typo
  EXPECT_EQ(rig.robot.moveJ(q, 1, 1).error().code, ErrorCode::Unreachable);
  EXPECT_EQ(rig.robot.snapshot().safetyMode, SafetyMode::ProtectiveStop);
}

TEST(SimRobot, SpeedLThenStopLDeceleratesAtTheGivenRate) {
  Rig rig;
  const double dt = rig.robot.controlPeriod(), v = 0.05, a = 0.5;
  const Pose start = rig.robot.snapshot().tcp;
  ASSERT_TRUE(rig.robot.speedL({v, 0, 0, 0, 0, 0}, a, 0).has_value());
  double prev = 0;
  for (int k = 0; k < static_cast<int>(0.5 / dt); ++k) {
    const RobotSnapshot s = rig.step();
    expectWithinJointLimits(s, kPi, 15.0, "speedl");
    ASSERT_LE(std::abs(linearSpeed(s) - prev) / dt, a * 1.001 + 1e-9);
    prev = linearSpeed(s);
  }
  RobotSnapshot s = rig.robot.snapshot();
  EXPECT_NEAR(s.tcpSpeed[0], v, 1e-9);
  EXPECT_NEAR(s.tcpSpeed[1], 0, 1e-9);
  EXPECT_NEAR(s.tcpSpeed[2], 0, 1e-9);
  EXPECT_LT(lineDistance(s.tcp.translation(), start.translation(), start.translation() + Eigen::Vector3d::UnitX()),
            1e-9);
  EXPECT_LT(rotationAngleBetween(s.tcp, start), 1e-9);

  const double xStop = s.tcp.translation().x();
  rig.robot.stopL(a);
  const int n = rig.stepUntil(isRest, 5000, [&](const RobotSnapshot& r) {
    expectWithinJointLimits(r, kPi, 15.0, "stopl");
    ASSERT_LE(std::abs(linearSpeed(r) - prev) / dt, a * 1.001 + 1e-9);
    prev = linearSpeed(r);
  });
  ASSERT_GT(n, 0);
  s = rig.robot.snapshot();
  EXPECT_NEAR(n * dt, v / a, 3 * dt);                                   // 0.1 s
  EXPECT_NEAR(s.tcp.translation().x() - xStop, v * v / (2 * a), 1e-4);  // 2.5 mm
  EXPECT_EQ(s.safetyMode, SafetyMode::Normal);
}

TEST(SimRobot, SpeedLWithATimeLimitStopsByItself) {
  Rig rig;
  ASSERT_TRUE(rig.robot.speedL({0, 0.03, 0, 0, 0, 0}, 0.5, 0.2).has_value());
  const int n = rig.stepUntil([](const RobotSnapshot& s) { return s.seq > 10 && s.steady; }, 5000);
  ASSERT_GT(n, 0);
  EXPECT_NEAR(n * rig.robot.controlPeriod(), 0.2 + 0.06, 0.01);  // runs 0.2 s, then 0.03 / 0.5 s to rest
}

TEST(SimRobot, WatchdogStopsTheProgramWhenInputsStop) {
  Rig rig;
  const double dt = rig.robot.controlPeriod();
  rig.robot.setWatchdog("input_int_register_0", 10.0);  // 0.1 s
  ASSERT_TRUE(rig.robot.speedL({0.04, 0, 0, 0, 0, 0}, 0.5, 0).has_value());
  double lastWrite = 0;
  for (int k = 0; k < 250; ++k) {
    lastWrite = rig.robot.snapshot().time;
    rig.robot.noteInputWritten("input_int_register_0");
    rig.robot.noteInputWritten("input_double_register_0");
    rig.step();
  }
  ASSERT_TRUE(rig.robot.snapshot().programRunning);
  int stopped = rig.stepUntil([](const RobotSnapshot& s) { return !s.programRunning; }, 1000,
                              [&](const RobotSnapshot&) { rig.robot.noteInputWritten("input_double_register_0"); });
  ASSERT_GT(stopped, 0);
  const double silence = rig.robot.snapshot().time - lastWrite;
  EXPECT_GT(silence, 0.1);
  EXPECT_LE(silence, 0.1 + dt + 1e-9);
  RobotSnapshot s = rig.robot.snapshot();
  EXPECT_EQ(s.runtimeState, RuntimeState::Stopped);
  EXPECT_TRUE(rig.sawEvent(ControllerEvent::Kind::Error, "watchdog"));
  ASSERT_GT(rig.stepUntil(isRest, 2000, [](const RobotSnapshot& r) { expectWithinJointLimits(r, kPi, 15.0, "wd"); }),
            0);
  EXPECT_FALSE(rig.robot.speedL({0.04, 0, 0, 0, 0, 0}, 0.5, 0).has_value());
}

/// Steps until the program stops: within the 0.1 s watchdog period (and a cycle) of the last write, made
/// `sinceWrite` cycles before.
void expectStoppedWithinThePeriod(Rig& rig, int sinceWrite) {
  const int stopped = rig.stepUntil([](const RobotSnapshot& s) { return !s.programRunning; }, 1000);
  ASSERT_GT(stopped, 0);
  EXPECT_LE((stopped + sinceWrite) * rig.robot.controlPeriod(), 0.1 + 2 * rig.robot.controlPeriod());
}

/// Cycles until the program stops with the reader of the inputs polling every cycle (at most 200).
int cyclesUntilStoppedWhileReading(Rig& rig) {
  int k = 0;
  for (; k < 200 && rig.robot.snapshot().programRunning; ++k) {
    rig.step(1);
    rig.robot.noteInputsPolled(true);
  }
  EXPECT_FALSE(rig.robot.snapshot().programRunning);
  return k;
}

TEST(SimRobot, WatchdogIsNotJudgedOnCyclesTheCellRunsLateToCatchUp) {
  Rig rig;
  rig.robot.setWatchdog("input_int_register_0", 10.0);  // 0.1 s
  rig.robot.noteInputWritten("input_int_register_0");
  // The cell's loop stalled for 0.3 s and runs its cycles back to back: no input could arrive meanwhile.
  for (int k = 0; k < 150; ++k) rig.robot.step(true);
  EXPECT_TRUE(rig.robot.snapshot().programRunning);
  // The host's write queued during the stall arrives; on-time cycles judge the watchdog again.
  rig.robot.noteInputWritten("input_int_register_0");
  rig.step(20);
  EXPECT_TRUE(rig.robot.snapshot().programRunning);
  // Silence on on-time cycles trips it within the period.
  expectStoppedWithinThePeriod(rig, 20);
  EXPECT_TRUE(rig.sawEvent(ControllerEvent::Kind::Error, "watchdog"));
}

TEST(SimRobot, AfterCatchingUpTheHostHasAWholePeriodToWriteAgain) {
  Rig rig;
  rig.robot.setWatchdog("input_int_register_0", 10.0);  // 0.1 s
  rig.robot.noteInputWritten("input_int_register_0");
  // The machine stalled (host and cell alike): the cell runs its late cycles back to back, then on time,
  // before the host, stalled too, has written again.
  for (int k = 0; k < 50; ++k) rig.robot.step(true);
  rig.step(40);  // 80 ms on time without a write
  EXPECT_TRUE(rig.robot.snapshot().programRunning) << "the cell blamed the host for the machine's stall";
  rig.robot.noteInputWritten("input_int_register_0");
  rig.step(20);
  EXPECT_TRUE(rig.robot.snapshot().programRunning);
  // A host that stays silent is still stopped within the period.
  expectStoppedWithinThePeriod(rig, 20);
}

TEST(SimRobot, WatchdogWaitsForItsReaderButNotForAHostThatLeft) {
  Rig rig;
  rig.robot.setWatchdog("input_int_register_0", 10.0);  // 0.1 s
  rig.robot.noteInputWritten("input_int_register_0");
  rig.robot.noteInputsPolled(true);
  // The session that reads the host's writes is not scheduled for 0.2 s: nobody could have seen a write.
  rig.step(100);
  EXPECT_TRUE(rig.robot.snapshot().programRunning) << "the host was blamed for the cell's own reader";
  // It runs and finds the write the host queued meanwhile.
  rig.robot.noteInputWritten("input_int_register_0");
  rig.robot.noteInputsPolled(true);
  // Then it keeps reading and sees nothing: stopped within the period.
  const int k = cyclesUntilStoppedWhileReading(rig);
  EXPECT_LE(k * rig.robot.controlPeriod(), 0.1 + 2 * rig.robot.controlPeriod());
}

TEST(SimRobot, AfterTheWholeMachineStalledTheHostHasAPeriodFromTheReadersWake) {
  Rig rig;
  rig.robot.setWatchdog("input_int_register_0", 10.0);  // 0.1 s
  rig.robot.noteInputWritten("input_int_register_0");
  rig.robot.noteInputsPolled(true);
  // Nothing ran for 0.2 s, neither the host nor the cell's reader; the reader wakes first and finds nothing.
  rig.step(100);
  rig.robot.noteInputsPolled(true);
  rig.step(5);
  rig.robot.noteInputsPolled(true);
  EXPECT_TRUE(rig.robot.snapshot().programRunning) << "the host was blamed for the machine's stall";
  // The host stays silent: stopped a period after the reader woke, not later.
  const int k = cyclesUntilStoppedWhileReading(rig);
  EXPECT_LE((5 + k) * rig.robot.controlPeriod(), 0.1 + 2 * rig.robot.controlPeriod());
  EXPECT_GE((5 + k) * rig.robot.controlPeriod(), 0.1 - 2 * rig.robot.controlPeriod());
}

TEST(SimRobot, WatchdogStopsTheProgramWhenTheWritingSessionEnds) {
  Rig rig;
  rig.robot.setWatchdog("input_int_register_0", 10.0);
  rig.robot.noteInputWritten("input_int_register_0");
  rig.robot.noteInputsPolled(true);
  rig.robot.noteInputsPolled(false);  // the host's connection closed
  expectStoppedWithinThePeriod(rig, 0);
}

struct Peak {
  double speed = 0, duration = 0;
};

Peak moveLPeak(double slider) {
  Rig rig;
  rig.robot.setSpeedSlider(slider);
  Pose target = rig.robot.snapshot().tcp;
  target.translation().x() += 0.2;
  EXPECT_TRUE(rig.robot.moveL(target, 0.1, 0.5).has_value());
  Peak p;
  const int n = rig.stepUntil(isRest, 20000, [&](const RobotSnapshot& s) {
    p.speed = std::max(p.speed, linearSpeed(s));
    EXPECT_DOUBLE_EQ(s.targetSpeedFraction, slider);
    EXPECT_DOUBLE_EQ(s.speedScaling, slider);
  });
  p.duration = n * rig.robot.controlPeriod();
  EXPECT_LT((rig.robot.snapshot().tcp.translation() - target.translation()).norm(), 1e-9);
  return p;
}

TEST(SimRobot, SpeedSliderAtHalfHalvesTheSpeed) {
  const Peak full = moveLPeak(1.0), half = moveLPeak(0.5);
  EXPECT_NEAR(full.speed, 0.1, 2e-3);
  EXPECT_NEAR(half.speed / full.speed, 0.5, 0.005);
  EXPECT_NEAR(half.duration / full.duration, 2.0, 0.01);
  std::printf("slider 1.0: peak %.5f m/s in %.3f s; slider 0.5: peak %.5f m/s in %.3f s\n", full.speed, full.duration,
              half.speed, half.duration);
}

TEST(SimRobot, StopJDeceleratesTheLeadingJointAtTheGivenRate) {
  Rig rig;
  Joints target = rig.robot.snapshot().q;
  target[0] += 2.0;
  target[2] -= 1.0;
  ASSERT_TRUE(rig.robot.moveJ(target, 1.0, 5.0).has_value());
  rig.step(static_cast<int>(0.5 / rig.robot.controlPeriod()));  // cruising at 1 rad/s
  ASSERT_NEAR(rig.robot.snapshot().qd[0], 1.0, 1e-9);
  const double q0 = rig.robot.snapshot().q[0];
  rig.robot.stopJ(2.0);
  const int n = rig.stepUntil(isRest, 5000, [](const RobotSnapshot& s) {
    expectWithinJointLimits(s, 1.0, 2.0, "stopj");
    EXPECT_NEAR(s.qd[2], -0.5 * s.qd[0], 1e-9);  // proportional: the joint-space direction is kept
  });
  ASSERT_GT(n, 0);
  const double dt = rig.robot.controlPeriod();
  EXPECT_NEAR(n * dt, 0.5, 2 * dt);                         // 1 rad/s at 2 rad/s^2
  EXPECT_NEAR(rig.robot.snapshot().q[0] - q0, 0.25, 1e-2);  // v^2 / 2a
  EXPECT_EQ(rig.robot.snapshot().safetyMode, SafetyMode::Normal);
}

TEST(SimRobot, ProtectiveStopDuringMotionBrakesWithinLimits) {
  Rig rig;
  Joints target = rig.robot.snapshot().q;
  target[0] += 2.0;
  ASSERT_TRUE(rig.robot.moveJ(target, kPi, 15.0).has_value());
  rig.step(static_cast<int>(0.4 / rig.robot.controlPeriod()));
  ASSERT_NEAR(rig.robot.snapshot().qd[0], kPi, 1e-9);
  rig.robot.protectiveStop("head too close");
  EXPECT_TRUE(rig.sawEvent(ControllerEvent::Kind::ProtectiveStop, "head too close"));
  const int n = rig.stepUntil(isRest, 5000, [](const RobotSnapshot& s) {
    expectWithinJointLimits(s, kPi, 15.0, "protective stop");
    EXPECT_EQ(s.safetyMode, SafetyMode::ProtectiveStop);
  });
  ASSERT_GT(n, 0);
  EXPECT_NEAR(n * rig.robot.controlPeriod(), kPi / 15.0, 2 * rig.robot.controlPeriod());
  // The move is gone: nothing resumes by itself after the unlock.
  rig.step(static_cast<int>(5.0 / rig.robot.controlPeriod()));
  const Joints held = rig.robot.snapshot().q;
  ASSERT_TRUE(rig.robot.unlockProtectiveStop().has_value());
  const RobotSnapshot s = rig.step(500);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.q[i], held[i]);
  EXPECT_TRUE(s.steady);
}

TEST(SimRobot, MoveWhileMovingStopsFirstThenMoves) {
  Rig rig;
  ASSERT_TRUE(rig.robot.speedL({0, 0.05, 0, 0, 0, 0}, 0.5, 0).has_value());
  rig.step(200);
  Pose target = rig.robot.snapshot().tcp;
  target.translation() += Eigen::Vector3d(0.05, -0.05, 0.02);
  ASSERT_TRUE(rig.robot.moveL(target, 0.1, 0.5).has_value());
  EXPECT_FALSE(rig.robot.snapshot().steady);
  ASSERT_GT(rig.stepUntil(isRest, 10000,
                          [](const RobotSnapshot& s) { expectWithinJointLimits(s, kPi, 15.0, "brake then movel"); }),
            0);
  EXPECT_LT((rig.robot.snapshot().tcp.translation() - target.translation()).norm(), 1e-9);
  EXPECT_EQ(rig.robot.snapshot().safetyMode, SafetyMode::Normal);
}

TEST(SimRobot, EventSinkMayCallBackIntoTheRobot) {
  // Events are delivered outside the robot's lock: a sink that reads the snapshot does not deadlock.
  SimRobot robot(runningParams());
  std::vector<SafetyMode> seen;
  robot.setEventSink([&](const ControllerEvent&) { seen.push_back(robot.snapshot().safetyMode); });
  robot.setProgramRunning(true);
  robot.protectiveStop("test");
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0], SafetyMode::ProtectiveStop);
}

TEST(SimRobot, IoBitsAndRegisters) {
  Rig rig;
  rig.robot.setToolDigitalOut(1, true);
  rig.robot.setStandardDigitalOut(3, true);
  rig.robot.setDigitalInput(17, true);
  rig.robot.setInputIntRegister(5, 42);
  rig.robot.setInputDoubleRegister(47, 1.5);
  rig.robot.setInputBitRegister(64, true);
  rig.robot.setOutputBitRegister(127, true);
  rig.robot.setStandardAnalogInput(1, 2.5);
  RobotSnapshot s = rig.robot.snapshot();
  EXPECT_EQ(s.io.digitalOutputs, (std::uint64_t{1} << 17) | (std::uint64_t{1} << 3));
  EXPECT_EQ(s.io.digitalInputs, std::uint64_t{1} << 17);
  EXPECT_EQ(rig.robot.inputIntRegister(5), 42);
  EXPECT_EQ(rig.robot.inputDoubleRegister(47), 1.5);
  EXPECT_TRUE(s.io.inputBitRegister.test(0));
  EXPECT_TRUE(s.io.outputBitRegister.test(63));
  EXPECT_EQ(s.io.standardAnalogInput[1], 2.5);
  rig.robot.setToolDigitalOut(1, false);
  EXPECT_EQ(rig.robot.snapshot().io.digitalOutputs, std::uint64_t{1} << 3);

  const size_t before = rig.events.size();
  rig.robot.setToolDigitalOut(2, true);
  rig.robot.setStandardDigitalOut(8, true);
  rig.robot.setInputIntRegister(48, 1);
  rig.robot.setInputBitRegister(63, true);
  EXPECT_EQ(rig.robot.snapshot().io.digitalOutputs, std::uint64_t{1} << 3);
  EXPECT_EQ(rig.events.size(), before + 4);
  EXPECT_EQ(rig.robot.inputIntRegister(48), 0);
}

}  // namespace
}  // namespace skinlaser::sim
