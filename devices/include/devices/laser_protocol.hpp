#pragma once
// The laser's remote-control line protocol (docs/laser_protocol.md): one ASCII request line, one reply
// line. Formatting and parsing shared by the client (devices) and the simulated laser's server (sim).
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "devices/laser.hpp"
#include "pipeline/error.hpp"
#include "pipeline/laser_params.hpp"

namespace skinlaser::devices {

/// TCP port of the laser's remote-control line protocol (the simulated cell's; a real laser's comes with it).
inline constexpr std::uint16_t kDefaultLaserControlPort = 30200;

enum class LaserParamKey { EnergyJ, SpotM, RateHz };
const char* toString(LaserParamKey key);  ///< "ENERGY_J", "SPOT_M", "RATE_HZ"

/// One line of the protocol from the console to the laser.
struct LaserSetCommand {
  LaserParamKey key = LaserParamKey::EnergyJ;
  double value = 0;
};
struct LaserGetStatusCommand {};
struct LaserStandbyCommand {};
using LaserCommand = std::variant<LaserSetCommand, LaserGetStatusCommand, LaserStandbyCommand>;

std::string formatCommand(const LaserCommand& command);  ///< without the line terminator
/// Parses a request; the error says what was wrong with it (unknown verb, key, non-numeric value...).
Expected<LaserCommand> parseCommand(std::string_view line);

/// The reply to GET STATUS.
struct LaserStatusReport {
  LaserState state = LaserState::Standby;
  bool emissionIndicator = false;
  bool interlockClosed = false;
  LaserParams params;
  std::uint64_t pulses = 0;    ///< emitted pulses since power-up
  std::uint64_t refused = 0;   ///< fire edges refused (not ready, interlock open, rate)
  double lastPulseTime = -1;   ///< laser (controller) time of the last pulse, s; -1 before the first
  double lastPulseEnergy = 0;  ///< J
  double time = 0;             ///< laser time of this report, s
  std::uint64_t seq = 0;       ///< laser cycle counter at this report
  std::string fault;           ///< empty: none
};

std::string formatStatus(const LaserStatusReport& status);
Expected<LaserStatusReport> parseStatus(std::string_view line);

/// Shortest round-trip decimal text of a double (locale independent).
std::string formatNumber(double value);
/// Parses a whole token as a finite or non-finite double; fails on anything else.
Expected<double> parseNumber(std::string_view token);

}  // namespace skinlaser::devices
