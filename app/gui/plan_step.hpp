#pragma once
// The Plan step: the laser settings (pattern, spot diameter, pulse energy, repetition rate; the fluence is
// derived and shown, never typed), each changed with large - / + buttons, checked against the cell's
// limits before a plan may be made (a refused set says why); the plan's figures per region (shots, Phi,
// treatment time, unreachable shots) and its preview in the 3D view: the shots as disks of the spot's
// diameter, the path through them, and the handpiece animated along it.
#include <functional>
#include <optional>
#include <string>

#include "pipeline/laser_params.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/shot_plan.hpp"

namespace skinlaser::app {

struct PlanSettings {
  ShotPattern pattern = ShotPattern::Hex;
  double spotDiameter = 0.004;  ///< m
  double pulseEnergy = 0.6;     ///< J
  double repetitionRate = 10;   ///< Hz
};

/// The settings as laser parameters, as they are (for the derived figures such as the fluence). Pure.
LaserParams toLaserParams(const PlanSettings& settings);
/// The settings as laser parameters, validated against `limits` (the error names the value and why). Pure.
Expected<LaserParams> laserParamsOf(const PlanSettings& settings, const LaserLimits& limits);

class PlanStep {
 public:
  enum class Action { None, Plan, SettingsChanged, PreviewChanged };

  PlanSettings settings;
  bool showShots = true;
  bool animate = false;

  /// The panel; `canPlan` is false (with `why`) while no region is selected or a task runs. `record` notes
  /// where each control is (its name).
  Action drawPanel(const LaserLimits& limits, bool canPlan, const std::string& why,
                   const std::function<void(const std::string&)>& record);

  /// The plan's figures: per region its shots, Phi and treatment time, then the totals (a table for a
  /// window over the 3D view).
  void drawFigures() const;

  void setPlan(ShotPlan plan, const LaserParams& laser, ShotPattern pattern);
  void clearPlan(const std::string& reason);
  const std::optional<ShotPlan>& plan() const { return m_plan; }
  const LaserParams& plannedLaser() const { return m_laser; }
  /// Why there is no plan (no plan yet, or it was dropped because the regions changed).
  const std::string& noPlanReason() const { return m_noPlanReason; }

  /// The handpiece's shot in the animation after `seconds` more (it moves at the plan's repetition rate,
  /// sped up `speedUp` times, and starts over at the end).
  std::optional<std::size_t> advanceAnimation(double seconds, double speedUp = 4.0);

 private:
  std::optional<ShotPlan> m_plan;
  LaserParams m_laser;
  ShotPattern m_pattern = ShotPattern::Hex;
  std::string m_noPlanReason = "no plan yet";
  double m_animationClock = 0;
};

}  // namespace skinlaser::app
