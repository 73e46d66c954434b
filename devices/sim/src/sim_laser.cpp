#include "sim/sim_laser.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "pipeline/ur_pose.hpp"

namespace skinlaser::sim {

using devices::LaserParamKey;
using devices::LaserState;

namespace {
constexpr int kToolOutputBit = 16;  // actual_digital_output_bits: tool outputs are bits 16-17
constexpr double kTimeEps = 1e-9;   // controller times are sums of periods

bool safetyChainOpen(SafetyMode mode) {
  return mode != SafetyMode::Normal && mode != SafetyMode::Reduced;
}
}  // namespace

SimLaser::SimLaser(SimRobot& robot, SimLaserParams params)
    : m_robot(robot), m_config(std::move(params)), m_params(m_config.initial), m_rng(m_config.seed) {}

void SimLaser::latchLocked(const std::string& reason) {
  if (m_state != LaserState::Standby || !m_latched) m_fault = reason;
  m_latched = true;
  m_state = LaserState::Standby;
}

void SimLaser::onCycle(const RobotSnapshot& snap) {
  const auto& w = m_config.wiring;
  std::lock_guard lock(m_mutex);
  m_time = snap.time;
  m_cycle = snap.seq;
  const bool arm = ((snap.io.digitalOutputs >> (kToolOutputBit + w.armToolOutput)) & 1u) != 0;
  const bool fire = ((snap.io.digitalOutputs >> (kToolOutputBit + w.fireToolOutput)) & 1u) != 0;
  m_safetyChainOpen = safetyChainOpen(snap.safetyMode);
  const bool interlock = m_interlockClosed && !m_safetyChainOpen;

  // State machine first: a condition that breaks in this cycle already refuses this cycle's edge.
  if (!arm) {
    m_latched = false;
    m_fault.clear();
    m_state = LaserState::Standby;
  } else if (!m_latched) {
    if (!interlock) {
      latchLocked(m_safetyChainOpen ? "robot safety stop opened the interlock" : "interlock open while armed");
    } else if (auto valid = validate(m_params, m_config.limits); !valid) {
      latchLocked("parameters invalid: " + valid.error().message);
    } else if (m_state == LaserState::Standby) {
      m_state = LaserState::Arming;
      m_armStart = snap.time;
    }
    if (m_state == LaserState::Arming && snap.time - m_armStart >= m_config.armDelay - kTimeEps) {
      m_state = LaserState::Ready;
    }
  }

  if (fire && !m_lastFire) {
    const bool rateOk =
        m_pulses.empty() || snap.time - m_pulses.back().time >= 1.0 / m_params.repetitionRate - kTimeEps;
    if (!interlock) {
      ++m_counters.refusedInterlock;
    } else if (m_state != LaserState::Ready) {
      ++m_counters.refusedNotReady;
    } else if (!rateOk) {
      ++m_counters.refusedRate;
    } else {
      std::normal_distribution<double> noise(0.0, m_config.energyNoise);
      SimPulse p;
      p.index = m_pulses.size() + 1;
      p.time = snap.time;
      p.cycle = snap.seq;
      const Pose flange = snap.tcp * fromUrPose(UrPose{snap.tcpOffset}).inverse();
      p.T_B_L = flange * m_config.T_E_L;
      p.energy = std::max(0.0, m_params.pulseEnergy * m_config.energyGain * (1.0 + noise(m_rng)));
      p.params = m_params;
      m_pulses.push_back(p);
      ++m_counters.pulses;
    }
  }
  m_lastFire = fire;

  const bool feedback = !m_pulses.empty() && snap.time - m_pulses.back().time < m_config.feedbackWidth - kTimeEps;
  // The energy monitor holds the pulse's energy by the time its feedback edge shows: the analog input is
  // set first, so that no state the controller publishes in between has the edge with the energy before it
  // (each input is its own update; the host reads the energy when it sees the edge).
  m_robot.setStandardAnalogInput(w.energyAnalogInput,
                                 m_pulses.empty() ? 0.0 : m_pulses.back().energy * w.voltsPerJoule);
  m_robot.setDigitalInput(w.pulseFeedbackInput, feedback);
  m_robot.setDigitalInput(w.emissionIndicatorInput, m_state != LaserState::Standby);
  m_robot.setDigitalInput(w.readyInput, m_state == LaserState::Ready);
}

Expected<void> SimLaser::setParam(LaserParamKey key, double value) {
  const auto& l = m_config.limits;
  auto check = [&](const char* name, double lo, double hi) -> Expected<void> {
    if (std::isfinite(value) && value >= lo && value <= hi) return {};
    std::ostringstream os;
    os << name << " " << value << " outside [" << lo << ", " << hi << "]";
    return makeError(ErrorCode::InvalidArgument, os.str());
  };
  Expected<void> ok;
  switch (key) {
    case LaserParamKey::EnergyJ:
      ok = check("ENERGY_J", l.minPulseEnergy, l.maxPulseEnergy);
      break;
    case LaserParamKey::SpotM:
      ok = check("SPOT_M", l.minSpotDiameter, l.maxSpotDiameter);
      break;
    case LaserParamKey::RateHz:
      ok = check("RATE_HZ", l.minRepetitionRate, l.maxRepetitionRate);
      break;
  }
  if (!ok) return ok;
  std::lock_guard lock(m_mutex);
  if (m_state != LaserState::Standby) latchLocked("parameters changed while armed");
  switch (key) {
    case LaserParamKey::EnergyJ:
      m_params.pulseEnergy = value;
      break;
    case LaserParamKey::SpotM:
      m_params.spotDiameter = value;
      break;
    case LaserParamKey::RateHz:
      m_params.repetitionRate = value;
      break;
  }
  return {};
}

void SimLaser::forceStandby(const std::string& reason) {
  std::lock_guard lock(m_mutex);
  latchLocked(reason);
}

void SimLaser::setInterlockClosed(bool closed) {
  std::lock_guard lock(m_mutex);
  m_interlockClosed = closed;
}

void SimLaser::setEnergyGain(double gain) {
  std::lock_guard lock(m_mutex);
  m_config.energyGain = gain;
}

devices::LaserStatusReport SimLaser::status() const {
  std::lock_guard lock(m_mutex);
  devices::LaserStatusReport s;
  s.state = m_state;
  s.emissionIndicator = m_state != LaserState::Standby;
  s.interlockClosed = m_interlockClosed && !m_safetyChainOpen;
  s.params = m_params;
  s.pulses = m_counters.pulses;
  s.refused = m_counters.refused();
  s.lastPulseTime = m_pulses.empty() ? -1.0 : m_pulses.back().time;
  s.lastPulseEnergy = m_pulses.empty() ? 0.0 : m_pulses.back().energy;
  s.time = m_time;
  s.seq = m_cycle;
  s.fault = m_fault;
  return s;
}

LaserState SimLaser::state() const {
  std::lock_guard lock(m_mutex);
  return m_state;
}

SimLaserCounters SimLaser::counters() const {
  std::lock_guard lock(m_mutex);
  return m_counters;
}

std::vector<SimPulse> SimLaser::pulses() const {
  std::lock_guard lock(m_mutex);
  return m_pulses;
}

std::string toJsonLine(const SimPulse& p) {
  using devices::formatNumber;
  const UrPose v = toUrPose(p.T_B_L);
  std::ostringstream os;
  os << "{\"pulse\":" << p.index << ",\"time\":" << formatNumber(p.time) << ",\"cycle\":" << p.cycle << ",\"pose\":[";
  for (int i = 0; i < 6; ++i) os << (i ? "," : "") << formatNumber(v.v[i]);
  os << "],\"energy_j\":" << formatNumber(p.energy) << ",\"set_energy_j\":" << formatNumber(p.params.pulseEnergy)
     << ",\"spot_m\":" << formatNumber(p.params.spotDiameter)
     << ",\"rate_hz\":" << formatNumber(p.params.repetitionRate) << "}";
  return os.str();
}

std::string SimLaser::pulseLogJsonLines() const {
  std::string out;
  for (const auto& p : pulses()) out += toJsonLine(p) + "\n";
  return out;
}

Expected<void> SimLaser::exportPulseLog(const std::filesystem::path& path) const {
  const std::string text = pulseLogJsonLines();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return makeError(ErrorCode::Io, "cannot write pulse log " + path.string());
  f << text;
  f.flush();
  if (!f) return makeError(ErrorCode::Io, "writing pulse log " + path.string() + " failed");
  return {};
}

}  // namespace skinlaser::sim
