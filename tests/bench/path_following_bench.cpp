// Path following of the simulated UR5 driven end to end over its sockets: the whole simulated cell
// (sim::SimCell, as `skinlaser sim` runs it) on loopback ports, the production driver devices::UrRobot
// (dashboard power-on, control-program upload on the secondary interface, commands and state over RTDE).
// The TCP follows a 0.15 m straight line at 40 mm/s with the tool along the face normal.
// Reported counters (per run):
//   max_cross_mm / rms_cross_mm   distance of the actual TCP from the line (target: max < 0.1 mm)
//   max_angle_mdeg                orientation error against the commanded orientation
//   speed_mm_s                    mean along-line speed over the middle third
//   lag_mm                        how far the TCP trails the streamed target (servoL only)
//   end_mm                        distance from the line's end once the motion has settled
// Args: servoL stream rate in Hz (host side); BM_MoveLLine runs the same line as one moveL.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "line_path.hpp"
#include "pipeline/ur5_kinematics.hpp"
#include "sim/sim_cell.hpp"

namespace {

using namespace std::chrono_literals;
using namespace skinlaser;

struct Cell {
  std::unique_ptr<sim::SimCell> cell;
  std::unique_ptr<devices::UrRobot> robot;
  std::string error;
};

Cell& cell() {
  static Cell c = [] {
    Cell out;
    sim::SimCellParams params;
    params.portOffset = 3000 + static_cast<int>(::getpid() % 200) * 100;
    params.robotPoweredOn = true;
    auto started = sim::SimCell::start(params);
    if (!started) {
      out.error = started.error().message;
      return out;
    }
    out.cell = std::move(*started);
    devices::UrRobotParams robotParams = devices::urRobotParams(params.config, params.portOffset);
    robotParams.maxStateAge =
        std::chrono::milliseconds(100);  // a shared benchmark host: do not abort on a late package
    auto robot = devices::UrRobot::connect(robotParams);
    if (!robot) {
      out.error = robot.error().message;
      return out;
    }
    out.robot = std::move(*robot);
    if (auto s = out.robot->startControl(); !s) out.error = s.error().message;
    return out;
  }();
  return c;
}

bool goToStart(benchmark::State& state, devices::UrRobot& robot) {
  auto q = checkReachable(test::lineStart(), robot.state().q);
  if (!q) {
    state.SkipWithError(q.error().message.c_str());
    return false;
  }
  if (auto m = robot.moveJ(*q, 1.5, 3.0); !m) {
    state.SkipWithError(m.error().message.c_str());
    return false;
  }
  std::this_thread::sleep_for(200ms);
  return true;
}

void report(benchmark::State& state, const test::LineScore& s, double endError) {
  state.counters["max_cross_mm"] = s.maxCrossTrack * 1e3;
  state.counters["rms_cross_mm"] = s.rmsCrossTrack * 1e3;
  state.counters["max_angle_mdeg"] = s.maxAngle * 180.0 / 3.141592653589793 * 1e3;
  state.counters["speed_mm_s"] = s.midSpeed * 1e3;
  state.counters["lag_mm"] = s.meanLag * 1e3;
  state.counters["end_mm"] = endError * 1e3;
  state.counters["samples"] = static_cast<double>(s.samples);
}

double endError(devices::UrRobot& robot) {
  return (robot.state().T_B_E.translation() - test::lineEnd().translation()).norm();
}

void BM_ServoLLine(benchmark::State& state) {
  Cell& c = cell();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  const double rate = static_cast<double>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    if (!goToStart(state, *c.robot)) return;
    (void)c.robot->takeHistory();
    const double commandStart = c.robot->state().controllerTime;
    state.ResumeTiming();
    auto streamed = test::streamLine(*c.robot, rate, 0.5);
    state.PauseTiming();
    if (!streamed) {
      state.SkipWithError(streamed.error().message.c_str());
      return;
    }
    report(state, test::scoreLine(c.robot->takeHistory(), commandStart), endError(*c.robot));
    state.ResumeTiming();
  }
}
BENCHMARK(BM_ServoLLine)->Arg(125)->Arg(500)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

void BM_MoveLLine(benchmark::State& state) {
  Cell& c = cell();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  for (auto _ : state) {
    state.PauseTiming();
    if (!goToStart(state, *c.robot)) return;
    (void)c.robot->takeHistory();
    state.ResumeTiming();
    auto moved = c.robot->moveL(test::lineEnd(), test::kLineSpeed, 0.5);
    state.PauseTiming();
    if (!moved) {
      state.SkipWithError(moved.error().message.c_str());
      return;
    }
    report(state, test::scoreLine(c.robot->takeHistory()), endError(*c.robot));
    state.ResumeTiming();
  }
}
BENCHMARK(BM_MoveLLine)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
