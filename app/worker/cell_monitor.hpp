#pragma once
// What the cell's devices report, for the status bar: the robot's mode, safety mode and program state
// (RTDE, a connection of its own with an output recipe only, so it never touches the registers the
// driver that moves the robot writes), the laser's state as the laser reports it (its remote-control
// port), and the three TOF sensors' readings with the zone they put the tool in (pipeline/safety_zone.hpp:
// a reading that is not a known distance counts as danger). A thread polls them; a device that is not
// there or drops is tried again every retry period, with its error kept for the operator. The UI reads a
// copy once per frame and never waits on a device. The monitor only reads: it commands nothing.
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "devices/laser_control_client.hpp"
#include "devices/tof10120.hpp"
#include "devices/ur_primary_protocol.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/safety_zone.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser::app {

struct CellMonitorParams {
  std::string robotHost = "127.0.0.1";
  int rtdePort = 30004;
  double rtdeFrequency = 10.0;  ///< Hz of the monitor's own state stream
  devices::LaserControlEndpoint laser;
  std::array<std::string, 3> tofDevices;  ///< serial devices of the three sensors; "" = none fitted
  devices::TofLimits tofLimits;
  std::chrono::milliseconds tofStaleAfter{300};
  SafetyConfig safety;  ///< zone distances
  std::chrono::milliseconds period{100};
  std::chrono::milliseconds retryPeriod{1000};
};

/// The monitor's parameters for a cell configuration: its robot (ports shifted by config.sim.portOffset),
/// the laser's control port (shifted likewise) and safety distances. A sensor whose device is "sim" has
/// no serial device of its own: its entry of `simulatedTofDevices` (the simulated cell's pseudo-terminals,
/// when the console started that cell) is used, or none.
CellMonitorParams cellMonitorParams(const CellConfig& config, const std::array<std::string, 3>& simulatedTofDevices);

struct RobotReport {
  bool connected = false;
  bool stale = true;  ///< no fresh state (see error)
  std::string error;  ///< why not connected or stale; empty when fresh
  devices::ur::RobotMode mode = devices::ur::RobotMode::Disconnected;
  devices::ur::SafetyMode safety = devices::ur::SafetyMode::Normal;
  devices::ur::RuntimeState runtime = devices::ur::RuntimeState::Stopped;
  Pose T_B_E = Pose::Identity();  ///< measured flange pose
};

struct LaserReport {
  bool connected = false;
  std::optional<devices::LaserStatusReport> status;  ///< the last status the laser sent (none while not connected)
  std::string error;
};

struct TofReport {
  std::array<devices::TofReading, 3> readings;
  std::array<std::string, 3> errors;  ///< per sensor: why it has no reading (not fitted, cannot open, ...)
  SafetyZone zone = SafetyZone::Danger;
  /// For the zone: metres, +infinity out of range, NaN unknown (as classifyZone takes them).
  std::array<double, 3> zoneReadings{};
};

struct CellReport {
  RobotReport robot;
  LaserReport laser;
  TofReport tof;
  std::uint64_t polls = 0;  ///< completed polling rounds
};

/// The zone readings of three sensor readings: a fresh distance, +infinity for out of range, else NaN.
std::array<double, 3> zoneReadings(const std::array<devices::TofReading, 3>& readings);

/// Status bar texts: "RUNNING, safety NORMAL, program PLAYING" / "not connected: <why>"; "STANDBY" (with
/// the fault latched, if any); "operation (TOF 124 / 126 / far mm)", "?" for an unknown reading.
std::string describe(const RobotReport& robot);
std::string describe(const LaserReport& laser);
std::string describe(const TofReport& tof);
/// The normal state, which the status bar shows plainly (anything else in the error colour): the robot
/// connected with fresh state in safety mode NORMAL or REDUCED; the laser in STANDBY with no fault; every
/// distance known.
bool isNormal(const RobotReport& robot);
bool isNormal(const LaserReport& laser);
bool isNormal(const TofReport& tof);

class CellMonitor {
 public:
  /// Starts the polling thread; it connects to each device in turn (nothing blocks the caller).
  explicit CellMonitor(CellMonitorParams params);
  /// Stops the thread and closes every connection.
  ~CellMonitor();
  CellMonitor(const CellMonitor&) = delete;
  CellMonitor& operator=(const CellMonitor&) = delete;

  CellReport report() const;

 private:
  struct Devices;
  void run();
  void pollRobot(Devices& d, CellReport& r, std::chrono::steady_clock::time_point now);
  void pollLaser(Devices& d, CellReport& r);
  void pollTof(Devices& d, CellReport& r, std::chrono::steady_clock::time_point now);

  CellMonitorParams m_params;
  mutable std::mutex m_mutex;
  CellReport m_report;
  std::mutex m_wakeMutex;
  std::condition_variable m_wake;
  std::atomic<bool> m_stop{false};
  std::thread m_thread;
};

}  // namespace skinlaser::app
