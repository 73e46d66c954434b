#pragma once
// What the simulated controller's RTDE variables mean: output values from a RobotSnapshot (or plausible
// constants for what the simulation does not model), and the effect of input packages on the SimRobot.
// State SimRobot has no place for (input bits 0-63, the configurable digital outputs, the analog output
// commands, the external wrench) is held here, server-wide, so that it reads back like on a controller.
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "devices/priority_inheritance_mutex.hpp"
#include "devices/rtde_protocol.hpp"
#include "sim/sim_robot.hpp"

namespace skinlaser::sim {

class RtdeServerIo {
 public:
  using Getter = std::function<devices::rtde::Value(const RobotSnapshot&)>;

  explicit RtdeServerIo(SimRobot& robot) : m_robot(robot) {}

  /// The value source of a readable variable (from the table), nullopt for an unknown or input-only name.
  std::optional<Getter> outputGetter(const std::string& name) const;
  /// Applies one input package: names and values in recipe order (types already checked).
  void applyInputs(const std::vector<std::string>& names, const std::vector<devices::rtde::Value>& values);

  /// Input bits 0-63 (input_bit_registers0_to_31 / 32_to_63 and input_bit_register_0..63).
  std::uint64_t lowInputBits() const;
  std::uint8_t configurableOutputs() const;

 private:
  struct Overlay {
    std::uint64_t lowInputBits = 0;
    std::uint8_t configurableOutputs = 0;
    std::uint8_t analogOutputTypes = 0;  ///< bit n: analog output n in voltage mode
    std::array<std::optional<double>, 2> analogOutputs;
    devices::rtde::Vector6d externalForceTorque{};
    std::uint32_t speedSliderMask = 0;
    double speedSliderFraction = 1.0;
    std::uint8_t standardOutputMask = 0, configurableOutputMask = 0, toolOutputMask = 0, analogOutputMask = 0;
  };
  Overlay overlay() const;

  SimRobot& m_robot;
  mutable devices::PriorityInheritanceMutex m_mutex;  // taken by the RTDE sessions (real-time threads)
  Overlay m_overlay;
};

}  // namespace skinlaser::sim
