#pragma once
// Laser pulse parameters. Fluence is derived (energy / spot area), never stored or entered.
#include <string>

#include "pipeline/error.hpp"

namespace skinlaser {

struct LaserParams {
  double spotDiameter = 0.004;   ///< metres
  double pulseEnergy = 0.6;      ///< joules
  double repetitionRate = 10.0;  ///< hertz

  double spotArea() const;        ///< m^2, pi d^2 / 4
  double fluence() const;         ///< J/m^2
  double fluenceJPerCm2() const;  ///< J/cm^2 (what the UI shows)
  /// Largest tool speed that keeps one spot between pulses (paper: |pi_dot_max| = d_l * tau_l), m/s.
  double maxToolSpeed() const { return spotDiameter * repetitionRate; }
};

/// Device and protocol limits the parameters are checked against (from the cell configuration).
struct LaserLimits {
  double minSpotDiameter = 0.001;
  double maxSpotDiameter = 0.010;
  double minPulseEnergy = 0.01;
  double maxPulseEnergy = 2.0;
  double minRepetitionRate = 1.0;
  double maxRepetitionRate = 10.0;
  double maxFluenceJPerCm2 = 12.0;
};

/// Accepts the set only if every value is finite and within limits, including the derived fluence;
/// otherwise the error names the first offending parameter and the reason.
Expected<LaserParams> validate(const LaserParams& p, const LaserLimits& limits);

}  // namespace skinlaser
