#include "gui/console.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "pipeline/cloud_io.hpp"
#include "pipeline/scan_frontal.hpp"
#include "pipeline/scan_segmentation.hpp"
#include "pipeline/shot_zones.hpp"
#include "render/plan_markers.hpp"
#include "render/region_colours.hpp"
#include "worker/plan_task.hpp"
#include "worker/scan_task.hpp"

using Clock = std::chrono::steady_clock;

namespace skinlaser::app {

namespace {

constexpr float kSidebarWidth = 440.0f;
constexpr float kStatusHeight = 88.0f;  // two lines: the devices, then the last message
constexpr float kButtonHeight = 64.0f;  // touch targets: at least 48 px
constexpr float kPi = 3.14159265f;

const ImVec4 kRed(0.80f, 0.16f, 0.16f, 1.0f), kRedHover(0.92f, 0.22f, 0.22f, 1.0f);
const ImVec4 kGreen(0.16f, 0.55f, 0.25f, 1.0f), kGreenHover(0.22f, 0.66f, 0.30f, 1.0f);
const ImVec4 kErrorText(1.0f, 0.45f, 0.40f, 1.0f), kMutedText(0.70f, 0.72f, 0.76f, 1.0f);

const char* stepName(ConsoleStep step) {
  switch (step) {
    case ConsoleStep::Scan:
      return "scan";
    case ConsoleStep::Clean:
      return "clean";
    case ConsoleStep::Regions:
      return "regions";
    case ConsoleStep::Plan:
      return "plan";
    case ConsoleStep::Treat:
      return "treat";
  }
  return "?";
}

bool bigButton(const char* label, bool enabled, const ImVec4* colour = nullptr, const ImVec4* hover = nullptr,
               float height = kButtonHeight) {
  if (!enabled) ImGui::BeginDisabled();
  if (colour) {
    ImGui::PushStyleColor(ImGuiCol_Button, *colour);
    ImGui::PushStyleColor(ImGuiCol_ButtonHovered, *hover);
    ImGui::PushStyleColor(ImGuiCol_ButtonActive, *colour);
  }
  const bool pressed = ImGui::Button(label, ImVec2(-1.0f, height));
  if (colour) ImGui::PopStyleColor(3);
  if (!enabled) ImGui::EndDisabled();
  return pressed && enabled;
}

}  // namespace

Console::Console(ConsoleParams params)
    : m_params(std::move(params)),
      m_monitor(std::make_unique<CellMonitor>(cellMonitorParams(m_params.config, m_params.simulatedTofDevices))) {
  m_selected.fill(false);
  ImGuiStyle& style = ImGui::GetStyle();
  style.FramePadding = ImVec2(14.0f, 12.0f);
  style.ItemSpacing = ImVec2(12.0f, 12.0f);
  style.WindowPadding = ImVec2(16.0f, 16.0f);
  style.FrameRounding = 6.0f;
  style.ScrollbarSize = 28.0f;
  style.GrabMinSize = 28.0f;
  if (m_params.openCloud) {
    auto cloud = readCloud(m_params.openCloud->string());
    if (!cloud) {
      m_message = cloud.error().message;
      m_messageIsError = true;
    } else {
      ScanOutcome opened;
      opened.dir = m_params.openCloud->parent_path();
      opened.cloud = std::move(*cloud);
      opened.summary = "opened " + m_params.openCloud->string();
      // A scan's cloud: its folder's scan.json gives the frontal camera, which segments it and turns it to
      // the operator. A cloud on its own is shown with its z axis up (the robot base frame's convention).
      if (auto frontal = readScanFrontal(opened.dir.string())) {
        opened.T_B_C = frontal->T_B_C;
        if (auto regions = segmentWithFrontal(opened.cloud.points, *frontal)) opened.regions = std::move(*regions);
      }
      openScan(std::move(opened));
      m_step = m_scan->regions ? ConsoleStep::Regions : ConsoleStep::Clean;
    }
  }
}

void Console::openScan(ScanOutcome scan) {
  m_scan = std::move(scan);
  m_clean.reset(m_scan->cloud.size());
  m_custom.reset(m_scan->cloud.size());
  m_selected.fill(false);
  for (FaceRegion r : kFaceRegions) {
    if (m_scan->regions && m_scan->regions->counts[static_cast<std::size_t>(r)] > 0)
      m_selected[static_cast<std::size_t>(r)] = true;
  }
  m_message = m_scan->summary;
  m_messageIsError = false;
  m_viewDirty = true;
  m_planStep.clearPlan("a new scan was opened");
  m_overlayDirty = true;
}

void Console::recordControl(const std::string& name) {
  const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  m_controls[name] = {static_cast<int>(lo.x), static_cast<int>(lo.y), static_cast<int>(hi.x - lo.x),
                      static_cast<int>(hi.y - lo.y)};
}

void Console::stop() {
  const TaskRunner::Status status = m_runner.status();
  m_runner.cancel();
  m_message = status.running ? "STOP: the running " + status.name + " was asked to stop (the robot stops)"
                             : "STOP: nothing was running";
  m_messageIsError = false;
}

void Console::startScan() {
  const std::filesystem::path dir = newScanFolder(m_params.workDir);
  auto pending = std::make_shared<ScanOutcome>();
  m_pending = pending;
  ScanTaskParams params;
  params.config = m_params.config;
  params.outDir = dir;
  params.landmarker.modelPath = m_params.landmarkModel;
  const bool started = m_runner.start(
      "scan",
      [params, pending](const TaskRunner::Progress& progress, const std::atomic<bool>& cancel) -> Expected<void> {
        auto summary = runScan(params, progress, cancel);
        if (!summary) return tl::unexpected(summary.error());
        progress("segmenting the seven regions");
        auto segmented = segmentScanFolder(params.outDir);
        if (!segmented) return tl::unexpected(segmented.error());
        pending->dir = params.outDir;
        pending->cloud = std::move(segmented->cloud);
        pending->T_B_C = segmented->frontal.T_B_C;
        pending->regions = std::move(segmented->segmentation);
        char line[160];
        std::snprintf(line, sizeof line, "%zu views, %zu skipped, %zu points; robot %.1f s, compute %.1f s",
                      summary->views, summary->skipped, summary->points, summary->motionSeconds,
                      summary->computeSeconds);
        pending->summary = line;
        progress(std::string("scan done: ") + line);
        return {};
      });
  if (!started) {
    m_message = "a task is running: wait for it or press STOP";
    m_messageIsError = true;
    return;
  }
  m_message.clear();
  m_messageIsError = false;
}

void Console::pickUpResults(render::Window& window) {
  const TaskRunner::Status& status = m_status;  // read once per frame
  if (status.finished && status.generation != m_pickedGeneration) {
    m_pickedGeneration = status.generation;
    if (status.failed) {
      m_message = status.error;
      m_messageIsError = !status.cancelled;  // the operator's STOP is not an error
    } else if (status.name == "scan" && m_pending) {
      openScan(std::move(*m_pending));
      m_pending.reset();
      m_step = ConsoleStep::Clean;
      if (auto ok = window.makeCurrent(); !ok) m_message = ok.error().message;
      showCloud(true);
      return;
    } else if (status.name == "plan" && m_pendingPlan) {
      m_planStep.setPlan(std::move(m_pendingPlan->plan), m_pendingPlan->laser, m_pendingPlan->pattern);
      char line[160];
      std::snprintf(line, sizeof line, "planned %zu shots (%zu reachable), Phi %.1f %% in %.1f s",
                    shotCount(*m_planStep.plan(), false), shotCount(*m_planStep.plan(), true),
                    100 * m_planStep.plan()->coverage.coveredFraction, m_pendingPlan->seconds);
      m_message = line;
      m_messageIsError = false;
      m_pendingPlan.reset();
      m_overlayDirty = true;
    } else if (!status.lines.empty()) {
      m_message = status.lines.back();
      m_messageIsError = false;
    }
    m_pending.reset();
    m_pendingPlan.reset();
  }
  if (m_viewDirty) showCloud(m_view.empty());
}

void Console::checkPlanStillValid() {
  if (!m_planStep.plan()) return;
  if (m_clean.kept() != m_plannedKept || m_selected != m_plannedSelected || m_custom.mask() != m_plannedCustom) {
    m_planStep.clearPlan("the points or the selected regions changed since it was made");
    m_overlayDirty = true;
  }
}

void Console::updateOverlay() {
  std::size_t visited = 0;
  if (m_dryRun && m_status.name == "dry_run") visited = m_dryRun->visited.load();
  std::optional<std::size_t> tool = m_planStep.advanceAnimation(ImGui::GetIO().DeltaTime);
  // While a dry run moves the robot (and after it, unless the animation is on), the tool is drawn where
  // the robot is: at the last shot the dry run reached (counted over reachable shots; found in plan order).
  const bool followRobot = m_dryRun && m_status.name == "dry_run" && (m_status.running || !m_planStep.animate);
  if (followRobot) tool.reset();
  if (followRobot && m_planStep.plan()) tool = indexOfReachable(*m_planStep.plan(), visited);
  if (!m_overlayDirty && visited == m_overlayVisited && tool == m_overlayTool) return;
  m_overlayDirty = false;
  m_overlayVisited = visited;
  m_overlayTool = tool;
  TriangleMesh mesh;
  if (m_planStep.plan() && m_planStep.showShots && (m_step == ConsoleStep::Plan || m_step == ConsoleStep::Treat)) {
    mesh = render::planPreviewMesh(*m_planStep.plan(), m_planStep.plannedLaser().spotDiameter, visited, tool);
  }
  m_toolZone.reset();
  if (tool && !mesh.triangles.empty()) {
    if (const PlannedShot* shot = shotAt(*m_planStep.plan(), *tool)) {
      ToolZone z;
      z.shot = *tool;
      z.rays = castTofRays(shot->pose.T_B_E, m_params.config.endEffector.tof, m_shown.points);
      const std::array<double, 3> readings = {z.rays[0].reading, z.rays[1].reading, z.rays[2].reading};
      z.zone = classifyZone(readings, m_params.config.safety);
      render::appendTofRays(mesh, z.rays, m_params.config.safety);
      m_toolZone = z;
    }
  }
  if (auto ok = m_view.setOverlay(mesh); !ok) {
    m_message = "3D view: " + ok.error().message;
    m_messageIsError = true;
  }
}

void Console::startPlan() {
  if (!m_scan || !m_scan->regions) return;
  auto laser = laserParamsOf(m_planStep.settings, m_params.config.laser.limits);
  if (!laser) {
    m_message = laser.error().message;
    m_messageIsError = true;
    return;
  }
  PlanTaskParams params;
  params.config = m_params.config;
  params.laser = *laser;
  params.pattern = m_planStep.settings.pattern;
  params.regions = regionsToPlan();
  params.source = "console";
  auto pending = std::make_shared<PlanOutcome>();
  pending->laser = *laser;
  pending->pattern = params.pattern;
  auto points = std::make_shared<std::vector<SurfacePoint>>(m_shown.points);
  auto labels = std::make_shared<std::vector<FaceRegion>>(m_shownLabels);
  const bool started = m_runner.start(
      "plan",
      [pending, points, labels, params, hasNormals = m_shown.hasNormals](const TaskRunner::Progress& progress,
                                                                         const std::atomic<bool>&) -> Expected<void> {
        progress("planning " + std::to_string(params.regions.size()) + " regions (" + toString(params.pattern) + ")");
        const auto start = Clock::now();
        auto planned = planRegions(*points, *labels, hasNormals, params);
        if (!planned) return tl::unexpected(planned.error());
        pending->seconds = std::chrono::duration<double>(Clock::now() - start).count();
        for (const std::string& line : describePlan(*planned, params.laser)) progress(line);
        pending->plan = std::move(planned->plan);
        return {};
      });
  if (!started) {
    m_message = "a task is running: wait for it or press STOP";
    m_messageIsError = true;
    return;
  }
  m_pendingPlan = pending;
  m_plannedKept = m_clean.kept();
  m_plannedSelected = m_selected;
  m_plannedCustom = m_custom.mask();
  m_message = "planning...";
  m_messageIsError = false;
}

void Console::startDryRun() {
  if (!m_planStep.plan()) return;
  auto progress = std::make_shared<DryRunProgress>();
  auto plan = std::make_shared<ShotPlan>(*m_planStep.plan());
  DryRunParams params = dryRunParams(m_params.config);
  params.motion.toolSpeed = m_planStep.plannedLaser().maxToolSpeed();
  const bool started = m_runner.start(
      "dry_run",
      [progress, plan, params](const TaskRunner::Progress& line, const std::atomic<bool>& cancel) -> Expected<void> {
        auto summary = runDryRun(*plan, params, line, *progress, cancel);
        if (!summary) return tl::unexpected(summary.error());
        return {};
      });
  if (!started) {
    m_message = "a task is running: wait for it or press STOP";
    m_messageIsError = true;
    return;
  }
  m_dryRun = progress;
  m_step = ConsoleStep::Treat;
  m_overlayDirty = true;
  m_message = "dry run started: the robot follows the plan, the laser stays disarmed";
  m_messageIsError = false;
}

void Console::showCloud(bool refit) {
  m_viewDirty = false;
  m_highlightShown = kHighlightUnknown;  // a new drawable has no highlight
  if (!m_scan) {
    m_view.clear();
    return;
  }
  // The kept points, their labels and the regions' kept counts.
  const std::vector<std::uint8_t>& kept = m_clean.kept();
  m_shown = Cloud{};
  m_shown.hasNormals = m_scan->cloud.hasNormals;
  m_shown.hasColors = m_scan->cloud.hasColors;
  m_shownToScan.clear();
  m_shownLabels.clear();
  std::vector<FaceRegion>& labels = m_shownLabels;
  m_keptCounts.fill(0);
  std::vector<FaceRegion> scanLabels;
  if (m_scan->regions) scanLabels = withCustomRegion(m_scan->regions->labels, m_custom.mask());
  for (std::size_t i = 0; i < m_scan->cloud.size(); ++i) {
    if (i < kept.size() && kept[i] == 0) continue;
    m_shown.points.push_back(m_scan->cloud.points[i]);
    m_shownToScan.push_back(i);
    if (m_scan->regions) {
      labels.push_back(scanLabels[i]);
      ++m_keptCounts[static_cast<std::size_t>(labels.back())];
    }
  }
  Cloud shown = m_shown;
  if (m_colourByRegion && m_scan->regions) render::colourByRegion(shown, labels, m_selected);
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  if (m_scan->regions) {
    model = render::viewFromPose(m_scan->T_B_C);  // the face looks at the operator as at the frontal camera
  } else {
    model.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // z up on the screen
  }
  if (auto ok = m_view.setCloud(shown, model, refit); !ok) {
    m_message = "cannot show the cloud: " + ok.error().message;
    m_messageIsError = true;
  }
}

void Console::frame(render::Window& window) {
  m_controls.clear();
  m_status = m_runner.status();
  m_cell = m_monitor->report();
  if (m_touchInput != window.touchInput()) m_touchInput = window.touchInput();  // a touchscreen came or went
  pickUpResults(window);
  const ImGuiIO& io = ImGui::GetIO();
  const float width = io.DisplaySize.x, height = io.DisplaySize.y;
  const float viewLeft = kSidebarWidth, viewTop = 0.0f;
  const float viewWidth = std::max(1.0f, width - kSidebarWidth), viewHeight = std::max(1.0f, height - kStatusHeight);

  // The sidebar and the status bar are opaque: filled here, their ImGui windows drawn without a background.
  const ImVec4 panel = ImGui::GetStyleColorVec4(ImGuiCol_WindowBg);
  const Eigen::Vector3f panelColour(panel.x, panel.y, panel.z);
  window.fillRect(0, 0, static_cast<int>(kSidebarWidth), static_cast<int>(height - kStatusHeight), panelColour);
  window.fillRect(0, static_cast<int>(height - kStatusHeight), static_cast<int>(width), static_cast<int>(kStatusHeight),
                  panelColour);
  drawSidebar(kSidebarWidth, height - kStatusHeight);
  m_controls["view"] = {static_cast<int>(viewLeft), static_cast<int>(viewTop), static_cast<int>(viewWidth),
                        static_cast<int>(viewHeight)};
  const bool cleaning = m_step == ConsoleStep::Clean && !m_view.empty();
  if (m_step != ConsoleStep::Regions && m_custom.armed()) m_custom.arm(false);
  const bool drawingCustom = m_step == ConsoleStep::Regions && m_custom.armed() && !m_view.empty();
  m_view.setLeftDragOrbits(!cleaning && !drawingCustom);
  if (drawingCustom) {
    std::string error;
    if (m_custom.handleView({viewLeft, viewTop, viewWidth, viewHeight}, m_view.screenView(), m_shown.points,
                            m_shownToScan, error)) {
      m_selected[static_cast<std::size_t>(FaceRegion::Custom)] = true;
      m_message = "custom region: " + std::to_string(m_custom.count()) + " points";
      m_messageIsError = false;
      showCloud(false);
    }
    if (!error.empty()) {
      m_message = error;
      m_messageIsError = true;
    }
  }
  if (cleaning) {
    std::string error;
    if (m_clean.handleView({viewLeft, viewTop, viewWidth, viewHeight}, m_view.screenView(), m_shown.points,
                           m_shownToScan, error, [this](const std::string& name) { recordControl(name); })) {
      m_viewDirty = true;
    }
    if (!error.empty()) {
      m_message = error;
      m_messageIsError = true;
    }
    if (m_viewDirty) showCloud(false);
  }
  // The points a pending polygon would delete, highlighted; nothing outside the Clean step.
  const std::size_t highlight = cleaning ? m_clean.pendingVersion() : kNoHighlight;
  if (highlight != m_highlightShown && !m_view.empty()) {
    const std::vector<std::uint8_t> none;
    if (auto ok = m_view.setHighlight(cleaning ? m_clean.pendingDeletion() : none); !ok) {
      m_message = "3D view: " + ok.error().message;
      m_messageIsError = true;
    }
    m_highlightShown = highlight;
  }
  checkPlanStillValid();
  updateOverlay();
  drawViewButtons(viewLeft, viewTop, viewWidth);
  drawStartStop(viewLeft, viewTop, viewWidth, viewHeight);
  if (m_step == ConsoleStep::Plan || m_step == ConsoleStep::Treat) drawPlanFigures(viewLeft, viewTop);
  drawStatusBar(height - kStatusHeight, width, kStatusHeight);
  if (auto ok = m_view.frame(window, viewLeft, viewTop, viewWidth, viewHeight); !ok) {
    m_message = "3D view: " + ok.error().message;
    m_messageIsError = true;
  }
  if (m_view.empty()) {
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    const char* hint = "No face yet: start a scan (step 1).";
    const ImVec2 size = ImGui::CalcTextSize(hint);
    draw->AddText(ImVec2(viewLeft + 0.5f * (viewWidth - size.x), viewTop + 0.5f * (viewHeight - size.y)),
                  ImGui::GetColorU32(kMutedText), hint);
  }
}

void Console::drawSidebar(float width, float height) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(width, height));
  ImGui::SetNextWindowBgAlpha(0.0f);  // filled by frame()
  ImGui::Begin("Steps", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
  ImGui::TextUnformatted("SkinLaser Console");
  ImGui::Separator();
  const float spacing = ImGui::GetStyle().ItemSpacing.x;
  const float third = (ImGui::GetContentRegionAvail().x - 2.0f * spacing) / 3.0f;
  auto stepButton = [&](const char* label, ConsoleStep step, float w) {
    const bool current = m_step == step;
    if (current) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ImGui::Button(label, ImVec2(w, kButtonHeight))) {
      m_step = step;
      m_overlayDirty = true;
    }
    recordControl(std::string("step_") + stepName(step));
    if (current) ImGui::PopStyleColor();
  };
  stepButton("1 Scan", ConsoleStep::Scan, third);
  ImGui::SameLine();
  stepButton("2 Clean", ConsoleStep::Clean, third);
  ImGui::SameLine();
  stepButton("3 Regions", ConsoleStep::Regions, third);
  const float half = 0.5f * (ImGui::GetContentRegionAvail().x - spacing);
  stepButton("4 Plan", ConsoleStep::Plan, half);
  ImGui::SameLine();
  stepButton("5 Treat", ConsoleStep::Treat, half);
  ImGui::Separator();

  // The step's panel fills the rest (START and STOP are over the 3D view).
  ImGui::BeginChild("panel", ImVec2(0, 0));
  if (m_step == ConsoleStep::Scan) drawScanPanel();
  if (m_step == ConsoleStep::Clean) {
    if (!m_scan) {
      ImGui::TextWrapped("Scan a face first.");
    } else if (m_clean.drawPanel([this](const std::string& name) { recordControl(name); })) {
      m_viewDirty = true;
    }
  }
  if (m_step == ConsoleStep::Regions) drawRegionsPanel();
  if (m_step == ConsoleStep::Plan) drawPlanPanel();
  if (m_step == ConsoleStep::Treat) drawTreatPanel();
  ImGui::EndChild();
  ImGui::End();
}

void Console::drawStartStop(float left, float top, float width, float height) {
  constexpr float kWide = 230.0f, kTall = 84.0f;
  const float windowWidth = 2.0f * kWide + 3.0f * 12.0f;
  ImGui::SetNextWindowPos(ImVec2(left + width - windowWidth - 12.0f, top + height - kTall - 84.0f));
  ImGui::SetNextWindowSize(ImVec2(windowWidth, kTall + 72.0f));
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("Treatment", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoSavedSettings);
  const TaskRunner::Status& status = m_status;  // read once per frame
  const bool canStart = m_planStep.plan() && shotCount(*m_planStep.plan(), true) > 0 && !status.running;
  ImGui::PushStyleColor(ImGuiCol_Text, kMutedText);
  if (canStart) {
    ImGui::TextUnformatted("START: dry run (laser disarmed)");
  } else {
    ImGui::TextUnformatted(status.running ? "START: wait for the task or STOP" : "START needs a plan (step 4)");
  }
  ImGui::PopStyleColor();
  ImGui::BeginChild("start", ImVec2(kWide, kTall));
  if (bigButton("START", canStart, &kGreen, &kGreenHover, kTall)) startDryRun();
  recordControl("start");
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("stop", ImVec2(kWide, kTall));
  if (bigButton("STOP", true, &kRed, &kRedHover, kTall)) stop();
  recordControl("stop");
  ImGui::EndChild();
  ImGui::End();
}

void Console::drawPlanFigures(float left, float top) {
  if (!m_planStep.plan()) return;
  ImGui::SetNextWindowPos(ImVec2(left + 12.0f, top + 12.0f));
  ImGui::SetNextWindowBgAlpha(0.6f);
  ImGui::Begin("Plan figures", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoInputs);
  m_planStep.drawFigures();
  if (m_toolZone) {
    // As the tool's three distance sensors would read at the shot drawn (mm), and the zone that gives.
    ImGui::Separator();
    const auto mm = [](double d) {
      if (std::isnan(d)) return std::string("?");
      if (std::isinf(d)) return std::string("-");
      return std::to_string(static_cast<int>(std::lround(d * 1e3)));
    };
    const std::array<TofRay, 3>& r = m_toolZone->rays;
    const Rgb c = render::zoneColour(m_toolZone->zone);
    ImGui::Text("Tool at shot %zu:", m_toolZone->shot + 1);
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, 1.0f), "%s zone",
                       toString(m_toolZone->zone));
    ImGui::Text("TOF %s / %s / %s mm", mm(r[0].reading).c_str(), mm(r[1].reading).c_str(), mm(r[2].reading).c_str());
  }
  ImGui::End();
}

void Console::drawScanPanel() {
  const TaskRunner::Status& status = m_status;  // read once per frame
  const bool scanning = status.running;
  ImGui::TextWrapped("Cell: %s", m_params.cellDescription.c_str());
  ImGui::TextWrapped("%d viewpoints, %.0f deg apart, %.0f mm from the face", m_params.config.scan.viewpoints,
                     m_params.config.scan.angle * 180.0 / kPi, m_params.config.scan.distance * 1e3);
  if (bigButton(scanning ? "Scanning..." : "Start scan", !scanning)) startScan();
  recordControl("start_scan");
  if (bigButton("Cancel scan", scanning)) stop();
  recordControl("cancel_scan");
  if (status.name == "scan") drawTaskLog(status, "Scan");
}

void Console::drawTaskLog(const TaskRunner::Status& status, const char* what) {
  ImGui::Separator();
  ImGui::Text("%s %s", what,
              status.running     ? "running"
              : status.cancelled ? "stopped"
              : status.failed    ? "failed"
                                 : "finished");
  ImGui::BeginChild("progress", ImVec2(0, 0), true);
  for (const std::string& line : status.lines) ImGui::TextWrapped("%s", line.c_str());
  if (status.failed) {
    ImGui::PushStyleColor(ImGuiCol_Text, status.cancelled ? kMutedText : kErrorText);
    ImGui::TextWrapped("%s", status.error.c_str());
    ImGui::PopStyleColor();
  }
  if (status.running) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
}

void Console::drawRegionsPanel() {
  if (!m_scan || !m_scan->regions) {
    ImGui::TextWrapped("Scan a face first: its seven regions come from the frontal view's landmarks.");
    return;
  }
  // Short enough for the sidebar; the buttons below say what they do ("[x] nose": tap to deselect).
  if (ImGui::Checkbox("Colour by region", &m_colourByRegion)) m_viewDirty = true;
  // Two columns laid out as the face is seen: the patient's right on the left of the screen.
  const float half = 0.5f * (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x);
  constexpr std::array<FaceRegion, 8> kGrid = {FaceRegion::RightCheek, FaceRegion::LeftCheek, FaceRegion::RightJaw,
                                               FaceRegion::LeftJaw,    FaceRegion::Forehead,  FaceRegion::Nose,
                                               FaceRegion::UpperLip,   FaceRegion::Custom};
  for (std::size_t i = 0; i < kGrid.size(); ++i) {
    if (i % 2 == 1) ImGui::SameLine();
    drawRegionButton(kGrid[i], half);
  }
  drawCustomRegionControls(half);
  const SegmentationResult& seg = *m_scan->regions;
  for (FaceRegion r : kFaceRegions) {
    if (const auto& error = seg.regionErrors[static_cast<std::size_t>(r)]) {
      ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
      ImGui::TextWrapped("%s: %s", toString(r), error->message.c_str());
      ImGui::PopStyleColor();
    }
  }
}

void Console::drawRegionButton(FaceRegion r, float width) {
  const auto k = static_cast<std::size_t>(r);
  const Rgb c = render::regionColour(r);
  const ImVec4 colour(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, 1.0f);
  const bool usable = m_keptCounts[k] > 0;
  ImGui::PushID(static_cast<int>(k));
  ImGui::PushStyleColor(ImGuiCol_Button, m_selected[k] ? colour : ImVec4(0.25f, 0.26f, 0.30f, 1.0f));
  // On a touchscreen the last tap stays "hovered": the hover colour must keep the label readable.
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, m_selected[k] ? colour : ImVec4(0.32f, 0.33f, 0.38f, 1.0f));
  ImGui::PushStyleColor(ImGuiCol_Text, m_selected[k] ? ImVec4(0.05f, 0.05f, 0.08f, 1.0f) : colour);
  char label[96];
  if (r == FaceRegion::Custom && m_custom.count() == 0) {
    std::snprintf(label, sizeof label, "custom\nnone drawn");
  } else {
    std::snprintf(label, sizeof label, "%s %s\n%zu points", m_selected[k] ? "[x]" : "[ ]", toString(r),
                  m_keptCounts[k]);
  }
  if (!usable) ImGui::BeginDisabled();
  if (ImGui::Button(label, ImVec2(width, 68.0f)) && usable) {
    m_selected[k] = !m_selected[k];
    m_viewDirty = true;
  }
  recordControl(std::string("region_") + toString(r));
  if (!usable) ImGui::EndDisabled();
  ImGui::PopStyleColor(3);
  ImGui::PopID();
}

void Console::drawCustomRegionControls(float width) {
  const bool armed = m_custom.armed();
  if (armed) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
  if (ImGui::Button(armed ? "Drawing..." : "Draw custom", ImVec2(width, 56.0f))) m_custom.arm(!armed);
  if (armed) ImGui::PopStyleColor();
  recordControl("custom_draw");
  ImGui::SameLine();
  const bool any = m_custom.count() > 0;
  if (!any) ImGui::BeginDisabled();
  if (ImGui::Button("Clear custom", ImVec2(width, 56.0f))) {
    m_custom.clear();
    m_selected[static_cast<std::size_t>(FaceRegion::Custom)] = false;
    m_viewDirty = true;
  }
  recordControl("custom_clear");
  if (!any) ImGui::EndDisabled();
  if (m_custom.armed()) {
    ImGui::TextWrapped("Loop a finger around the skin to treat.");
  }
}

std::vector<FaceRegion> Console::regionsToPlan() const {
  std::vector<FaceRegion> regions;
  auto add = [&](FaceRegion r) {
    const auto k = static_cast<std::size_t>(r);
    if (m_selected[k] && m_keptCounts[k] > 0) regions.push_back(r);
  };
  for (FaceRegion r : kFaceRegions) add(r);
  add(FaceRegion::Custom);
  return regions;
}

void Console::drawPlanPanel() {
  if (!m_scan || !m_scan->regions) {
    ImGui::TextWrapped("Scan a face and select regions first.");
    return;
  }
  const TaskRunner::Status& status = m_status;  // read once per frame
  const std::size_t selected = regionsToPlan().size();
  const bool canPlan = selected > 0 && !status.running;
  const std::string why = status.running ? "A task is running." : selected == 0 ? "Select a region (step 3)." : "";
  const PlanStep::Action action = m_planStep.drawPanel(m_params.config.laser.limits, canPlan, why,
                                                       [this](const std::string& name) { recordControl(name); });
  if (action == PlanStep::Action::Plan) startPlan();
  if (action == PlanStep::Action::SettingsChanged) {
    m_planStep.clearPlan("the laser settings changed since it was made");
    m_overlayDirty = true;
  }
  if (action == PlanStep::Action::PreviewChanged) m_overlayDirty = true;
  if (status.name == "plan" && (status.running || status.failed)) drawTaskLog(status, "Planning");
}

void Console::drawTreatPanel() {
  const TaskRunner::Status& status = m_status;  // read once per frame
  if (!m_planStep.plan()) {
    ImGui::TextWrapped("No plan: %s. Make one in step 4.", m_planStep.noPlanReason().c_str());
  } else {
    const ShotPlan& plan = *m_planStep.plan();
    const LaserParams& laser = m_planStep.plannedLaser();
    ImGui::TextWrapped("Plan: %zu shots in %zu regions, spot %.1f mm, %.0f mJ, %.0f Hz, %.2f J/cm2.",
                       shotCount(plan, false), plan.regions.size(), 1e3 * laser.spotDiameter, 1e3 * laser.pulseEnergy,
                       laser.repetitionRate, laser.fluenceJPerCm2());
    ImGui::PushStyleColor(ImGuiCol_Text, kMutedText);
    ImGui::TextWrapped(
        "No treatment executive yet: START runs the plan on the robot as a dry run. The laser is never armed; "
        "visited shots turn orange.");
    ImGui::PopStyleColor();
  }
  if (m_dryRun && status.name == "dry_run") {
    ImGui::Text("Shots reached: %zu of %zu", m_dryRun->visited.load(), m_dryRun->total.load());
    drawTaskLog(status, "Dry run");
  }
}

void Console::drawViewButtons(float left, float top, float width) {
  // Two columns along the view's right edge, clear of the plan's figures (top left) and of START / STOP
  // (bottom right).
  constexpr float kSize = 96.0f;
  const float windowWidth = 2.0f * kSize + ImGui::GetStyle().ItemSpacing.x + 2.0f * ImGui::GetStyle().WindowPadding.x;
  ImGui::SetNextWindowPos(ImVec2(left + width - windowWidth, top));
  ImGui::Begin("View", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBackground);  // the buttons alone: less to blend over the 3D view
  const ImVec2 b(kSize, 64.0f);
  const float step = 15.0f * kPi / 180.0f;
  if (ImGui::Button("+", b)) m_view.zoomBy(1.25f);
  ImGui::SameLine();
  if (ImGui::Button("-", b)) m_view.zoomBy(0.8f);
  if (ImGui::Button("Up", b)) m_view.orbitBy(0.0f, step);
  ImGui::SameLine();
  if (ImGui::Button("Down", b)) m_view.orbitBy(0.0f, -step);
  if (ImGui::Button("Left", b)) m_view.orbitBy(-step, 0.0f);
  ImGui::SameLine();
  if (ImGui::Button("Right", b)) m_view.orbitBy(step, 0.0f);
  if (ImGui::Button("Fit", b)) m_view.refit();
  ImGui::End();
}

void Console::drawStatusBar(float top, float width, float height) {
  ImGui::SetNextWindowPos(ImVec2(0, top));
  ImGui::SetNextWindowSize(ImVec2(width, height));
  ImGui::SetNextWindowBgAlpha(0.0f);  // filled by frame()
  ImGui::Begin("Status", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoSavedSettings);
  const TaskRunner::Status& status = m_status;  // read once per frame
  const CellReport& cell = m_cell;              // likewise
  std::string task;
  if (status.running && status.name == "scan") task = "Scanning.   ";
  if (status.running && status.name == "dry_run" && m_dryRun) {
    task = "Dry run, shot " + std::to_string(m_dryRun->visited.load()) + " of " +
           std::to_string(m_dryRun->total.load()) + ".   ";
  }
  // Anything but a robot in NORMAL safety mode, a laser in STANDBY and known distances is shown in the
  // error colour: the operator must not misread a fault for the normal state.
  const auto item = [](const char* label, const std::string& text, bool normal) {
    ImGui::TextUnformatted(label);
    ImGui::SameLine(0.0f, 6.0f);
    ImGui::PushStyleColor(ImGuiCol_Text, normal ? ImGui::GetStyleColorVec4(ImGuiCol_Text) : kErrorText);
    ImGui::TextUnformatted(text.c_str());
    ImGui::PopStyleColor();
    ImGui::SameLine(0.0f, 20.0f);
  };
  item("Robot:", describe(cell.robot), isNormal(cell.robot));
  item("Laser:", describe(cell.laser), isNormal(cell.laser));
  item("Zone:", describe(cell.tof), isNormal(cell.tof));
  ImGui::NewLine();
  if (!task.empty()) {
    ImGui::TextUnformatted(task.c_str());
    ImGui::SameLine(0.0f, 0.0f);
  }
  if (!m_message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, m_messageIsError ? kErrorText : kMutedText);
    ImGui::TextUnformatted(m_message.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

std::string Console::describeView() const {
  if (m_view.empty()) return "no cloud";
  std::string text = std::to_string(m_shown.size()) + " points";
  if (m_view.lastMovingPointsDrawn() > 0) {
    text += " (" + std::to_string(m_view.lastMovingPointsDrawn()) + " of them while moving, those facing the eye)";
  }
  return text;
}

std::string Console::describeState() const {
  std::ostringstream s;
  const TaskRunner::Status status = m_runner.status();
  s << "step " << stepName(m_step) << "\n";
  s << "task " << (status.generation == 0 ? "none" : status.name) << " "
    << (status.running     ? "running"
        : status.cancelled ? "cancelled"
        : status.failed    ? "failed"
        : status.finished  ? "done"
                           : "-")
    << "\n";
  if (status.failed) s << "error " << status.error << "\n";
  if (m_scan) {
    s << "scan " << m_scan->dir.string() << "\n";
    s << "cloud points " << m_shown.size() << " of " << m_scan->cloud.size() << "\n";
    s << "clean edits " << m_clean.edits() << " history " << m_clean.historySize() << "\n";
    s << "polygon pending "
      << std::count(m_clean.pendingDeletion().begin(), m_clean.pendingDeletion().end(), std::uint8_t{1}) << "\n";
    if (m_scan->regions) {
      s << "regions";
      for (FaceRegion r : kFaceRegions) s << " " << toString(r) << "=" << m_keptCounts[static_cast<std::size_t>(r)];
      s << "\ncustom points " << m_keptCounts[static_cast<std::size_t>(FaceRegion::Custom)] << " drawing "
        << (m_custom.armed() ? 1 : 0);
      s << "\nselected";
      for (FaceRegion r : kFaceRegions)
        if (m_selected[static_cast<std::size_t>(r)]) s << " " << toString(r);
      if (m_selected[static_cast<std::size_t>(FaceRegion::Custom)]) s << " " << toString(FaceRegion::Custom);
      s << "\n";
    }
  }
  {
    const PlanSettings& p = m_planStep.settings;
    const auto laser = laserParamsOf(p, m_params.config.laser.limits);
    s << "settings pattern " << toString(p.pattern) << " spot_mm " << 1e3 * p.spotDiameter << " energy_mj "
      << 1e3 * p.pulseEnergy << " rate_hz " << p.repetitionRate << " fluence_j_cm2 "
      << toLaserParams(p).fluenceJPerCm2() << " valid " << (laser ? 1 : 0) << "\n";
    if (!laser) s << "settings_refused " << laser.error().message << "\n";
  }
  if (const auto& plan = m_planStep.plan()) {
    s << "plan shots " << shotCount(*plan, false) << " reachable " << shotCount(*plan, true) << " phi "
      << plan->coverage.coveredFraction << " overlap " << plan->coverage.overlapFraction << " regions";
    for (const RegionPlan& r : plan->regions) s << " " << r.name << ":" << r.shots.size();
    s << "\n";
  } else {
    s << "plan none " << m_planStep.noPlanReason() << "\n";
  }
  if (m_toolZone) {
    s << "tool shot " << m_toolZone->shot << " zone " << toString(m_toolZone->zone) << " tof_mm";
    for (const TofRay& r : m_toolZone->rays) s << " " << (std::isfinite(r.reading) ? r.reading * 1e3 : -1.0);
    s << "\n";
  }
  {
    const CellReport& cell = m_cell;  // as this frame shows it
    s << "cell_robot " << (cell.robot.connected ? "connected" : "disconnected") << " "
      << (cell.robot.stale ? "stale" : "fresh") << " mode " << devices::ur::toString(cell.robot.mode) << " safety "
      << devices::ur::toString(cell.robot.safety) << " program " << devices::ur::toString(cell.robot.runtime) << "\n";
    s << "cell_laser " << (cell.laser.status ? devices::toString(cell.laser.status->state) : "unknown") << " fault "
      << (cell.laser.status && !cell.laser.status->fault.empty() ? cell.laser.status->fault : "none") << "\n";
    s << "cell_zone " << toString(cell.tof.zone) << " tof_mm";
    for (const double d : cell.tof.zoneReadings)
      s << " " << (std::isfinite(d) ? d * 1e3 : std::isinf(d) ? 9999.0 : -1.0);
    s << "\n";
  }
  s << "touch_input " << m_touchInput << "\n";
  if (m_dryRun) s << "dry_run visited " << m_dryRun->visited.load() << " of " << m_dryRun->total.load() << "\n";
  for (const auto& [name, r] : m_controls) {
    s << "control " << name << " " << r[0] << " " << r[1] << " " << r[2] << " " << r[3] << "\n";
  }
  s << "message " << (m_messageIsError ? "error " : "") << m_message << "\n";
  return s.str();
}

}  // namespace skinlaser::app
