#include "gui/console.hpp"

#include <imgui.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

#include "gui/region_colours.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/scan_frontal.hpp"
#include "worker/scan_task.hpp"

namespace skinlaser::app {

namespace {

constexpr float kSidebarWidth = 440.0f;
constexpr float kStatusHeight = 56.0f;
constexpr float kButtonHeight = 64.0f;  // touch targets: at least 48 px
constexpr float kPi = 3.14159265f;

const ImVec4 kRed(0.80f, 0.16f, 0.16f, 1.0f), kRedHover(0.92f, 0.22f, 0.22f, 1.0f);
const ImVec4 kGreen(0.16f, 0.55f, 0.25f, 1.0f), kGreenHover(0.22f, 0.66f, 0.30f, 1.0f);
const ImVec4 kErrorText(1.0f, 0.45f, 0.40f, 1.0f), kMutedText(0.70f, 0.72f, 0.76f, 1.0f);

/// A scan folder under the work folder named by the local time, e.g. scan-20261216-142501.
std::filesystem::path newScanFolder(const std::filesystem::path& work) {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char name[64];
  std::strftime(name, sizeof name, "scan-%Y%m%d-%H%M%S", &local);
  std::filesystem::path dir = work / name;
  for (int k = 2; std::filesystem::exists(dir); ++k) dir = work / (std::string(name) + "-" + std::to_string(k));
  return dir;
}

/// The frontal camera's frame turned to the viewer's (x right, y up, z towards the viewer): the face, which
/// looks at that camera, looks at the operator.
Eigen::Matrix4f displayFromBase(const Pose& T_B_C) {
  Eigen::Matrix4f S = Eigen::Matrix4f::Identity();
  S(1, 1) = -1.0f;
  S(2, 2) = -1.0f;
  return S * T_B_C.inverse().matrix().cast<float>();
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

Console::Console(ConsoleParams params) : m_params(std::move(params)) {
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
        FrontalView view;
        view.intrinsics = frontal->intrinsics;
        view.T_W_C = frontal->T_B_C;
        if (auto regions = segmentFace(opened.cloud.points, frontal->landmarks, view)) {
          opened.regions = std::move(*regions);
        }
      }
      openScan(std::move(opened));
      m_step = m_scan->regions ? ConsoleStep::Regions : ConsoleStep::Clean;
    }
  }
}

void Console::openScan(ScanOutcome scan) {
  m_scan = std::move(scan);
  m_clean.reset(m_scan->cloud.size());
  m_selected.fill(false);
  for (FaceRegion r : kFaceRegions) {
    if (m_scan->regions && m_scan->regions->counts[static_cast<std::size_t>(r)] > 0)
      m_selected[static_cast<std::size_t>(r)] = true;
  }
  m_message = m_scan->summary;
  m_messageIsError = false;
  m_viewDirty = true;
}

void Console::recordControl(const std::string& name) {
  const ImVec2 lo = ImGui::GetItemRectMin(), hi = ImGui::GetItemRectMax();
  m_controls[name] = {static_cast<int>(lo.x), static_cast<int>(lo.y), static_cast<int>(hi.x - lo.x),
                      static_cast<int>(hi.y - lo.y)};
}

void Console::stop() {
  const bool running = m_runner.status().running;
  m_runner.cancel();
  m_message = running ? "STOP: the running task was asked to stop (the robot stops)" : "STOP: nothing was running";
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
        progress("reading the fused cloud");
        auto cloud = readCloud(summary->cloudPath.string());
        if (!cloud) return tl::unexpected(cloud.error());
        auto frontal = readScanFrontal(params.outDir.string());
        if (!frontal) return tl::unexpected(frontal.error());
        progress("segmenting the seven regions");
        FrontalView view;
        view.intrinsics = frontal->intrinsics;
        view.T_W_C = frontal->T_B_C;
        auto regions = segmentFace(cloud->points, frontal->landmarks, view);
        if (!regions) return tl::unexpected(regions.error());
        pending->dir = params.outDir;
        pending->cloud = std::move(*cloud);
        pending->T_B_C = frontal->T_B_C;
        pending->regions = std::move(*regions);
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
  const TaskRunner::Status status = m_runner.status();
  if (status.finished && status.generation != m_pickedGeneration) {
    m_pickedGeneration = status.generation;
    if (status.failed) {
      m_message = status.error;
      m_messageIsError = true;
    } else if (m_pending) {
      openScan(std::move(*m_pending));
      m_pending.reset();
      m_step = ConsoleStep::Clean;
      if (auto ok = window.makeCurrent(); !ok) m_message = ok.error().message;
      showCloud(true);
      return;
    }
  }
  if (m_viewDirty) showCloud(m_view.empty());
}

void Console::showCloud(bool refit) {
  m_viewDirty = false;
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
  std::vector<FaceRegion> labels;
  m_keptCounts.fill(0);
  for (std::size_t i = 0; i < m_scan->cloud.size(); ++i) {
    if (i < kept.size() && kept[i] == 0) continue;
    m_shown.points.push_back(m_scan->cloud.points[i]);
    m_shownToScan.push_back(i);
    if (m_scan->regions) {
      labels.push_back(m_scan->regions->labels[i]);
      ++m_keptCounts[static_cast<std::size_t>(labels.back())];
    }
  }
  Cloud shown = m_shown;
  if (m_colourByRegion && m_scan->regions) colourByRegion(shown, labels, m_selected);
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();
  if (m_scan->regions) {
    model = displayFromBase(m_scan->T_B_C);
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
  pickUpResults(window);
  const ImGuiIO& io = ImGui::GetIO();
  const float width = io.DisplaySize.x, height = io.DisplaySize.y;
  const float viewLeft = kSidebarWidth, viewTop = 0.0f;
  const float viewWidth = std::max(1.0f, width - kSidebarWidth), viewHeight = std::max(1.0f, height - kStatusHeight);

  drawSidebar(kSidebarWidth, height - kStatusHeight);
  m_controls["view"] = {static_cast<int>(viewLeft), static_cast<int>(viewTop), static_cast<int>(viewWidth),
                        static_cast<int>(viewHeight)};
  const bool cleaning = m_step == ConsoleStep::Clean && !m_view.empty();
  m_view.setLeftDragOrbits(!cleaning);
  if (cleaning) {
    std::string error;
    if (m_clean.handleView({viewLeft, viewTop, viewWidth, viewHeight}, m_view.screenView(), m_shown.points,
                           m_shownToScan, error)) {
      m_viewDirty = true;
    }
    if (!error.empty()) {
      m_message = error;
      m_messageIsError = true;
    }
    if (m_viewDirty) showCloud(false);
  }
  drawViewButtons(viewLeft, viewTop, viewWidth);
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
  ImGui::Begin("Steps", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
  ImGui::TextUnformatted("SkinLaser Console");
  ImGui::Separator();
  const float third = (ImGui::GetContentRegionAvail().x - 2.0f * ImGui::GetStyle().ItemSpacing.x) / 3.0f;
  auto stepButton = [&](const char* label, ConsoleStep step) {
    const bool current = m_step == step;
    if (current) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (ImGui::Button(label, ImVec2(third, kButtonHeight))) m_step = step;
    recordControl(step == ConsoleStep::Scan ? "step_scan" : step == ConsoleStep::Clean ? "step_clean" : "step_regions");
    if (current) ImGui::PopStyleColor();
  };
  stepButton("1 Scan", ConsoleStep::Scan);
  ImGui::SameLine();
  stepButton("2 Clean", ConsoleStep::Clean);
  ImGui::SameLine();
  stepButton("3 Regions", ConsoleStep::Regions);
  ImGui::Separator();

  // The step's panel, above START and STOP, which stay at the bottom.
  const float controls = kButtonHeight + 16.0f + 2.0f * ImGui::GetTextLineHeightWithSpacing() + 40.0f;
  ImGui::BeginChild("panel", ImVec2(0, std::max(100.0f, ImGui::GetContentRegionAvail().y - controls)));
  if (m_step == ConsoleStep::Scan) drawScanPanel();
  if (m_step == ConsoleStep::Clean) {
    if (!m_scan) {
      ImGui::TextWrapped("Scan a face first.");
    } else if (m_clean.drawPanel([this](const std::string& name) { recordControl(name); })) {
      m_viewDirty = true;
    }
  }
  if (m_step == ConsoleStep::Regions) drawRegionsPanel();
  ImGui::EndChild();

  ImGui::Separator();
  ImGui::PushStyleColor(ImGuiCol_Text, kMutedText);
  ImGui::TextWrapped("START runs a plan: planning is not in this console yet.");
  ImGui::PopStyleColor();
  const float column = 0.5f * (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x);
  ImGui::BeginChild("start", ImVec2(column, kButtonHeight + 16.0f));
  bigButton("START", false, &kGreen, &kGreenHover, kButtonHeight + 16.0f);
  recordControl("start");
  ImGui::EndChild();
  ImGui::SameLine();
  ImGui::BeginChild("stop", ImVec2(column, kButtonHeight + 16.0f));
  if (bigButton("STOP", true, &kRed, &kRedHover, kButtonHeight + 16.0f)) stop();
  recordControl("stop");
  ImGui::EndChild();
  ImGui::End();
}

void Console::drawScanPanel() {
  const TaskRunner::Status status = m_runner.status();
  const bool scanning = status.running;
  ImGui::TextWrapped("Cell: %s", m_params.cellDescription.c_str());
  ImGui::TextWrapped("%d viewpoints, %.0f deg apart, %.0f mm from the face", m_params.config.scan.viewpoints,
                     m_params.config.scan.angle * 180.0 / kPi, m_params.config.scan.distance * 1e3);
  if (bigButton(scanning ? "Scanning..." : "Start scan", !scanning)) startScan();
  recordControl("start_scan");
  if (bigButton("Cancel scan", scanning)) stop();
  recordControl("cancel_scan");
  if (status.generation > 0) {
    ImGui::Separator();
    ImGui::TextUnformatted(status.running ? "Progress" : (status.failed ? "Scan failed" : "Scan finished"));
    ImGui::BeginChild("progress", ImVec2(0, 0), true);
    for (const std::string& line : status.lines) ImGui::TextWrapped("%s", line.c_str());
    if (status.failed) {
      ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
      ImGui::TextWrapped("%s", status.error.c_str());
      ImGui::PopStyleColor();
    }
    if (status.running) ImGui::SetScrollHereY(1.0f);
    ImGui::EndChild();
  }
}

void Console::drawRegionsPanel() {
  if (!m_scan || !m_scan->regions) {
    ImGui::TextWrapped("Scan a face first: its seven regions come from the frontal view's landmarks.");
    return;
  }
  if (ImGui::Checkbox("Colour by region", &m_colourByRegion)) m_viewDirty = true;
  ImGui::TextWrapped("Tap a region to select or deselect it.");
  const SegmentationResult& seg = *m_scan->regions;
  for (FaceRegion r : kFaceRegions) {
    const auto k = static_cast<std::size_t>(r);
    const Rgb c = regionColour(r);
    const ImVec4 colour(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, 1.0f);
    const bool usable = m_keptCounts[k] > 0;
    ImGui::PushID(static_cast<int>(k));
    ImGui::PushStyleColor(ImGuiCol_Button, m_selected[k] ? colour : ImVec4(0.25f, 0.26f, 0.30f, 1.0f));
    // On a touchscreen the last tap stays "hovered": the hover colour must keep the label readable.
    ImGui::PushStyleColor(ImGuiCol_ButtonHovered, m_selected[k] ? colour : ImVec4(0.32f, 0.33f, 0.38f, 1.0f));
    ImGui::PushStyleColor(ImGuiCol_Text, m_selected[k] ? ImVec4(0.05f, 0.05f, 0.08f, 1.0f) : colour);
    char label[96];
    std::snprintf(label, sizeof label, "%s %s  (%zu points)", m_selected[k] ? "[x]" : "[ ]", toString(r),
                  m_keptCounts[k]);
    if (!usable) ImGui::BeginDisabled();
    if (ImGui::Button(label, ImVec2(-1.0f, kButtonHeight - 8.0f)) && usable) {
      m_selected[k] = !m_selected[k];
      m_viewDirty = true;
    }
    recordControl(std::string("region_") + toString(r));
    if (!usable) ImGui::EndDisabled();
    ImGui::PopStyleColor(3);
    if (seg.regionErrors[k]) {
      ImGui::PushStyleColor(ImGuiCol_Text, kErrorText);
      ImGui::TextWrapped("%s", seg.regionErrors[k]->message.c_str());
      ImGui::PopStyleColor();
    }
    ImGui::PopID();
  }
}

void Console::drawViewButtons(float left, float top, float width) {
  constexpr float kSize = 96.0f;
  ImGui::SetNextWindowPos(ImVec2(left + width - (kSize + 12.0f) * 3 - 24.0f, top + 12.0f));
  ImGui::SetNextWindowBgAlpha(0.35f);
  ImGui::Begin("View", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
  const ImVec2 b(kSize, 64.0f);
  const float step = 15.0f * kPi / 180.0f;
  if (ImGui::Button("+", b)) m_view.zoomBy(1.25f);
  ImGui::SameLine();
  if (ImGui::Button("Up", b)) m_view.orbitBy(0.0f, step);
  ImGui::SameLine();
  if (ImGui::Button("-", b)) m_view.zoomBy(0.8f);
  if (ImGui::Button("Left", b)) m_view.orbitBy(-step, 0.0f);
  ImGui::SameLine();
  if (ImGui::Button("Fit", b)) m_view.refit();
  ImGui::SameLine();
  if (ImGui::Button("Right", b)) m_view.orbitBy(step, 0.0f);
  ImGui::Dummy(b);
  ImGui::SameLine();
  if (ImGui::Button("Down", b)) m_view.orbitBy(0.0f, -step);
  ImGui::End();
}

void Console::drawStatusBar(float top, float width, float height) {
  ImGui::SetNextWindowPos(ImVec2(0, top));
  ImGui::SetNextWindowSize(ImVec2(width, height));
  ImGui::Begin("Status", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoSavedSettings);
  const TaskRunner::Status status = m_runner.status();
  const char* robot = status.running && status.name == "scan" ? "scanning" : "idle (connects for a scan)";
  ImGui::Text("Robot: %s   |   Laser: disarmed   |", robot);
  ImGui::SameLine();
  if (!m_message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, m_messageIsError ? kErrorText : kMutedText);
    ImGui::TextUnformatted(m_message.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

std::string Console::describeState() const {
  std::ostringstream s;
  const TaskRunner::Status status = m_runner.status();
  s << "step " << (m_step == ConsoleStep::Scan ? "scan" : m_step == ConsoleStep::Clean ? "clean" : "regions") << "\n";
  s << "task " << (status.generation == 0 ? "none" : status.name) << " "
    << (status.running    ? "running"
        : status.failed   ? "failed"
        : status.finished ? "done"
                          : "-")
    << "\n";
  if (status.failed) s << "error " << status.error << "\n";
  if (m_scan) {
    s << "scan " << m_scan->dir.string() << "\n";
    s << "cloud points " << m_shown.size() << " of " << m_scan->cloud.size() << "\n";
    s << "clean edits " << m_clean.edits() << " history " << m_clean.historySize() << "\n";
    if (m_scan->regions) {
      s << "regions";
      for (FaceRegion r : kFaceRegions) s << " " << toString(r) << "=" << m_keptCounts[static_cast<std::size_t>(r)];
      s << "\nselected";
      for (FaceRegion r : kFaceRegions)
        if (m_selected[static_cast<std::size_t>(r)]) s << " " << toString(r);
      s << "\n";
    }
  }
  for (const auto& [name, r] : m_controls) {
    s << "control " << name << " " << r[0] << " " << r[1] << " " << r[2] << " " << r[3] << "\n";
  }
  s << "message " << (m_messageIsError ? "error " : "") << m_message << "\n";
  return s.str();
}

}  // namespace skinlaser::app
