#include "gui/plan_step.hpp"

#include <imgui.h>

#include <cmath>
#include <cstdio>

#include "pipeline/shot_zones.hpp"

namespace skinlaser::app {

namespace {

constexpr float kButtonHeight = 64.0f;
const ImVec4 kErrorText(1.0f, 0.45f, 0.40f, 1.0f), kMutedText(0.70f, 0.72f, 0.76f, 1.0f),
    kWarningText(0.94f, 0.75f, 0.24f, 1.0f);

/// A value changed with - and + buttons (touch: no keyboard), shown in the UI's unit, its label on the left.
bool stepper(const char* id, const char* label, double& value, double step, double shownPerSi, const char* unit,
             const std::function<void(const std::string&)>& record) {
  bool changed = false;
  ImGui::PushID(id);
  ImGui::AlignTextToFramePadding();
  ImGui::TextUnformatted(label);
  ImGui::SameLine(118.0f);
  const ImVec2 button(kButtonHeight, kButtonHeight);
  if (ImGui::Button("-", button)) {
    value = std::round((value - step) / step) * step;
    changed = true;
  }
  record(std::string(id) + "_minus");
  ImGui::SameLine();
  char text[64];
  std::snprintf(text, sizeof text, "%.4g %s", value * shownPerSi, unit);
  const float middle = ImGui::GetContentRegionAvail().x - button.x - ImGui::GetStyle().ItemSpacing.x;
  ImGui::Button(text, ImVec2(middle, kButtonHeight));  // the value, large; tapping it does nothing
  ImGui::SameLine();
  if (ImGui::Button("+", button)) {
    value = std::round((value + step) / step) * step;
    changed = true;
  }
  record(std::string(id) + "_plus");
  ImGui::PopID();
  return changed;
}

}  // namespace

LaserParams toLaserParams(const PlanSettings& settings) {
  LaserParams p;
  p.spotDiameter = settings.spotDiameter;
  p.pulseEnergy = settings.pulseEnergy;
  p.repetitionRate = settings.repetitionRate;
  return p;
}

Expected<LaserParams> laserParamsOf(const PlanSettings& settings, const LaserLimits& limits) {
  return validate(toLaserParams(settings), limits);
}

void PlanStep::setPlan(ShotPlan plan, const LaserParams& laser, ShotPattern pattern) {
  m_plan = std::move(plan);
  m_laser = laser;
  m_pattern = pattern;
  m_animationClock = 0;
}

void PlanStep::clearPlan(const std::string& reason) {
  if (!m_plan) return;
  m_plan.reset();
  m_noPlanReason = reason;
  animate = false;
}

std::optional<std::size_t> PlanStep::advanceAnimation(double seconds, double speedUp) {
  if (!m_plan || !animate) return std::nullopt;
  const std::size_t n = shotCount(*m_plan, false);
  if (n == 0) return std::nullopt;
  m_animationClock += seconds * speedUp * m_laser.repetitionRate;
  return static_cast<std::size_t>(std::fmod(m_animationClock, static_cast<double>(n)));
}

PlanStep::Action PlanStep::drawPanel(const LaserLimits& limits, bool canPlan, const std::string& why,
                                     const std::function<void(const std::string&)>& record) {
  Action action = Action::None;
  const float half = 0.5f * (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x);
  auto patternButton = [&](const char* label, ShotPattern p, const char* name) {
    const bool current = settings.pattern == p;
    if (current) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ImGui::Button(label, ImVec2(half, kButtonHeight)) && !current) {
      settings.pattern = p;
      action = Action::SettingsChanged;
    }
    record(name);
    if (current) ImGui::PopStyleColor();
  };
  patternButton("S-path (paper)", ShotPattern::SPath, "pattern_spath");
  ImGui::SameLine();
  patternButton("Hexagonal", ShotPattern::Hex, "pattern_hex");
  if (stepper("spot", "Spot", settings.spotDiameter, 0.0005, 1e3, "mm", record)) action = Action::SettingsChanged;
  if (stepper("energy", "Energy", settings.pulseEnergy, 0.05, 1e3, "mJ", record)) action = Action::SettingsChanged;
  if (stepper("rate", "Rate", settings.repetitionRate, 1.0, 1.0, "Hz", record)) action = Action::SettingsChanged;

  const auto laser = laserParamsOf(settings, limits);
  ImGui::Text("Fluence %.2f J/cm2 (derived)", toLaserParams(settings).fluenceJPerCm2());
  if (!laser) {
    ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
    ImGui::TextWrapped("Refused: %s", laser.error().message.c_str());
    ImGui::PopStyleColor();
  }
  const bool enabled = canPlan && laser.has_value();
  if (!enabled) ImGui::BeginDisabled();
  if (ImGui::Button("Plan the selected regions", ImVec2(-1.0f, kButtonHeight)) && enabled) action = Action::Plan;
  if (!enabled) ImGui::EndDisabled();
  record("make_plan");
  if (!canPlan && !why.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kMutedText);
    ImGui::TextWrapped("%s", why.c_str());
    ImGui::PopStyleColor();
  }

  if (!m_plan) {
    ImGui::PushStyleColor(ImGuiCol_Text, kMutedText);
    ImGui::TextWrapped("No plan: %s.", m_noPlanReason.c_str());
    ImGui::PopStyleColor();
    return action;
  }
  if (ImGui::Checkbox("Shots", &showShots)) action = Action::PreviewChanged;
  record("show_shots");
  ImGui::SameLine();
  if (ImGui::Checkbox("Animate tool", &animate)) action = Action::PreviewChanged;
  record("animate_tool");
  return action;
}

void PlanStep::drawFigures() const {
  if (!m_plan) return;
  if (ImGui::BeginTable("plan", 4, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
    ImGui::TableSetupColumn("Region");
    ImGui::TableSetupColumn("Shots");
    ImGui::TableSetupColumn("Phi");
    ImGui::TableSetupColumn("Time");
    ImGui::TableHeadersRow();
    double seconds = 0;
    for (const RegionPlan& r : m_plan->regions) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(r.name.c_str());
      if (r.error) {
        ImGui::TableNextColumn();
        ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
        ImGui::TextUnformatted(r.error->message.c_str());
        ImGui::PopStyleColor();
        continue;
      }
      ImGui::TableNextColumn();
      if (r.unreachable > 0) {
        ImGui::Text("%zu (%zu out of reach)", r.shots.size(), r.unreachable);
      } else {
        ImGui::Text("%zu", r.shots.size());
      }
      ImGui::TableNextColumn();
      ImGui::Text("%.0f %%", 100 * r.coverage.coveredFraction);
      ImGui::TableNextColumn();
      ImGui::Text("%.0f s", r.treatmentTime);
      seconds += r.treatmentTime;
    }
    ImGui::EndTable();
    ImGui::Text("All: %zu shots, Phi %.1f %%, %.0f s", shotCount(*m_plan, false),
                100 * m_plan->coverage.coveredFraction, seconds);
    ImGui::Text("%s, %.1f mm, %.0f mJ, %.0f Hz, %.2f J/cm2", toString(m_pattern), 1e3 * m_laser.spotDiameter,
                1e3 * m_laser.pulseEnergy, m_laser.repetitionRate, m_laser.fluenceJPerCm2());
    if (std::size_t bad = shotCount(*m_plan, false) - shotCount(*m_plan, true); bad > 0) {
      ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
      ImGui::Text("%zu shots out of reach (red): not visited", bad);
      ImGui::PopStyleColor();
    }
    if (const std::size_t off = shotsOutsideOperationZone(*m_plan); off > 0) {
      // As the TOF sensors would read over this face: there the laser would not fire.
      ImGui::PushStyleColor(ImGuiCol_Text, kWarningText);
      ImGui::Text("%zu shots outside the TOF operation zone", off);
      ImGui::PopStyleColor();
    }
  }
}

}  // namespace skinlaser::app
