#include "pipeline/laser_params.hpp"

#include <cmath>
#include <sstream>

namespace skinlaser {

double LaserParams::spotArea() const {
  return M_PI * spotDiameter * spotDiameter / 4.0;
}
double LaserParams::fluence() const {
  return pulseEnergy / spotArea();
}
double LaserParams::fluenceJPerCm2() const {
  return fluence() * 1e-4;
}

namespace {
Expected<LaserParams> rangeError(const char* name, double value, double lo, double hi, const char* unit, double scale) {
  std::ostringstream os;
  os << "laser " << name << " ";
  if (!std::isfinite(value)) {
    os << "is not a finite number";
  } else {
    os << value * scale << " " << unit << " is outside [" << lo * scale << ", " << hi * scale << "] " << unit;
  }
  return makeError(ErrorCode::InvalidArgument, os.str());
}
bool within(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}
}  // namespace

Expected<LaserParams> validate(const LaserParams& p, const LaserLimits& l) {
  if (!within(p.spotDiameter, l.minSpotDiameter, l.maxSpotDiameter))
    return rangeError("spot diameter", p.spotDiameter, l.minSpotDiameter, l.maxSpotDiameter, "mm", 1e3);
  if (!within(p.pulseEnergy, l.minPulseEnergy, l.maxPulseEnergy))
    return rangeError("pulse energy", p.pulseEnergy, l.minPulseEnergy, l.maxPulseEnergy, "mJ", 1e3);
  if (!within(p.repetitionRate, l.minRepetitionRate, l.maxRepetitionRate))
    return rangeError("repetition rate", p.repetitionRate, l.minRepetitionRate, l.maxRepetitionRate, "Hz", 1.0);
  if (!within(p.fluenceJPerCm2(), 0.0, l.maxFluenceJPerCm2)) {
    std::ostringstream os;
    os << "laser fluence " << p.fluenceJPerCm2() << " J/cm2 (energy / spot area) exceeds the limit of "
       << l.maxFluenceJPerCm2 << " J/cm2";
    return makeError(ErrorCode::InvalidArgument, os.str());
  }
  return p;
}

}  // namespace skinlaser
