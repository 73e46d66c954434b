#include "gui/clean_tool.hpp"

#include <imgui.h>

#include <algorithm>

namespace skinlaser::app {

namespace {

constexpr float kButtonHeight = 56.0f;
constexpr double kMinStrokeStep = 4.0;  ///< px between freehand lasso samples
constexpr ImU32 kLassoColour = IM_COL32(255, 230, 60, 255);

bool toggle(const char* label, bool on, float width) {
  if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
  const bool pressed = ImGui::Button(label, ImVec2(width, kButtonHeight));
  if (on) ImGui::PopStyleColor();
  return pressed;
}

}  // namespace

Eigen::Vector2d pointerInView(const Eigen::Vector4f& rect, bool& over) {
  const ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2d mouse(io.MousePos.x - rect[0], io.MousePos.y - rect[1]);
  over = !io.WantCaptureMouse && mouse.x() >= 0 && mouse.y() >= 0 && mouse.x() < rect[2] && mouse.y() < rect[3];
  return mouse;
}

bool trackFreehand(const Eigen::Vector4f& rect, std::vector<Eigen::Vector2d>& lasso, bool& drawing) {
  bool over = false;
  const Eigen::Vector2d mouse = pointerInView(rect, over);
  if (over && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    drawing = true;
    lasso.assign(1, mouse);
  }
  if (drawing && ImGui::IsMouseDown(ImGuiMouseButton_Left) && (mouse - lasso.back()).norm() >= kMinStrokeStep) {
    lasso.push_back(mouse);
  }
  if (drawing && ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
    drawing = false;
    if (lasso.size() >= 3) return true;
    lasso.clear();
  }
  return false;
}

void drawLassoOutline(const Eigen::Vector4f& rect, std::span<const Eigen::Vector2d> lasso) {
  ImDrawList* draw = ImGui::GetForegroundDrawList();
  for (std::size_t i = 1; i < lasso.size(); ++i) {
    draw->AddLine(ImVec2(rect[0] + float(lasso[i - 1].x()), rect[1] + float(lasso[i - 1].y())),
                  ImVec2(rect[0] + float(lasso[i].x()), rect[1] + float(lasso[i].y())), kLassoColour, 3.0f);
  }
}

std::vector<std::uint8_t> applySelection(const std::vector<std::uint8_t>& kept,
                                         std::span<const std::size_t> shownToScan,
                                         std::span<const std::uint8_t> selected, bool deleteInside) {
  std::vector<std::uint8_t> out = kept;
  if (selected.size() != shownToScan.size()) return out;
  for (std::size_t i = 0; i < shownToScan.size(); ++i) {
    const std::size_t k = shownToScan[i];
    if (k >= out.size()) continue;
    if ((selected[i] != 0) == deleteInside) out[k] = 0;
  }
  return out;
}

void CleanTool::updatePending(const ScreenView& view, std::span<const SurfacePoint> shown) {
  const bool polygon = options.shape == LassoShape::Polygon && m_lasso.size() >= 3;
  const Eigen::Matrix4d viewProjection = view.projection * view.view;
  if (!polygon) {
    if (m_pending.empty()) return;
    m_pending.clear();
    ++m_pendingVersion;
    m_pendingCorners = 0;
    return;
  }
  if (pendingIsCurrent(viewProjection, shown.size())) return;
  ScreenSelectionParams params;
  params.visibleOnly = options.visibleOnly;
  auto selected = selectInPolygon(shown, m_lasso, view, params);
  m_pending.assign(shown.size(), 0);
  m_pendingSelection.clear();
  if (selected) {
    for (std::size_t i = 0; i < shown.size() && i < selected->size(); ++i)
      m_pending[i] = ((*selected)[i] != 0) == options.deleteInside ? 1 : 0;
    m_pendingSelection = std::move(*selected);
  }
  m_pendingCorners = m_lasso.size();
  m_pendingOptions = options;
  m_pendingView = viewProjection;
  m_pendingPoints = shown.size();
  ++m_pendingVersion;
}

bool CleanTool::pendingIsCurrent(const Eigen::Matrix4d& viewProjection, std::size_t points) const {
  return !m_pending.empty() && m_pendingCorners == m_lasso.size() &&
         m_pendingOptions.deleteInside == options.deleteInside && m_pendingOptions.visibleOnly == options.visibleOnly &&
         m_pendingView == viewProjection && m_pendingPoints == points;
}

void CleanTool::reset(std::size_t points) {
  m_history.assign(1, std::vector<std::uint8_t>(points, 1));
  m_current = 0;
  m_lasso.clear();
  m_drawing = false;
}

std::size_t CleanTool::keptCount() const {
  return static_cast<std::size_t>(std::count(kept().begin(), kept().end(), std::uint8_t{1}));
}

bool CleanTool::drawPanel(const std::function<void(const std::string&)>& record) {
  const float half = 0.5f * (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x);
  ImGui::TextWrapped("Draw on the face to select points.");
  if (toggle("Free hand", options.shape == LassoShape::Freehand, half)) {
    options.shape = LassoShape::Freehand;
    m_lasso.clear();
  }
  record("clean_freehand");
  ImGui::SameLine();
  if (toggle("Polygon", options.shape == LassoShape::Polygon, half)) {
    options.shape = LassoShape::Polygon;
    m_lasso.clear();
  }
  record("clean_polygon");
  if (toggle("Delete inside", options.deleteInside, half)) options.deleteInside = true;
  record("clean_delete_inside");
  ImGui::SameLine();
  if (toggle("Keep inside", !options.deleteInside, half)) options.deleteInside = false;
  record("clean_keep_inside");
  if (toggle("All depths", !options.visibleOnly, half)) options.visibleOnly = false;
  record("clean_all_depths");
  ImGui::SameLine();
  if (toggle("Visible only", options.visibleOnly, half)) options.visibleOnly = true;
  record("clean_visible_only");
  if (options.shape == LassoShape::Polygon) {
    ImGui::TextWrapped("Tap the corners, then Apply (%zu corners).", m_lasso.size());
  }
  ImGui::Separator();
  bool changed = false;
  const bool canUndo = m_current > 0, canRedo = m_current + 1 < m_history.size();
  if (!canUndo) ImGui::BeginDisabled();
  if (ImGui::Button("Undo", ImVec2(half, kButtonHeight))) {
    --m_current;
    changed = true;
  }
  record("clean_undo");
  if (!canUndo) ImGui::EndDisabled();
  ImGui::SameLine();
  if (!canRedo) ImGui::BeginDisabled();
  if (ImGui::Button("Redo", ImVec2(half, kButtonHeight))) {
    ++m_current;
    changed = true;
  }
  record("clean_redo");
  if (!canRedo) ImGui::EndDisabled();
  if (!canUndo) ImGui::BeginDisabled();
  if (ImGui::Button("Reset to the scan", ImVec2(-1.0f, kButtonHeight))) {
    // Undoable too: the reset is an edit of its own.
    m_history.resize(m_current + 1);
    m_history.push_back(std::vector<std::uint8_t>(kept().size(), 1));
    ++m_current;
    changed = true;
  }
  record("clean_reset");
  if (!canUndo) ImGui::EndDisabled();
  ImGui::Text("%zu of %zu points kept, %zu edits", keptCount(), kept().size(), m_current);
  return changed;
}

bool CleanTool::apply(const ScreenView& view, std::span<const SurfacePoint> shown,
                      std::span<const std::size_t> shownToScan, std::string& error) {
  // A polygon's selection was made for its preview (updatePending) unless something changed since.
  const bool previewed = options.shape == LassoShape::Polygon && !m_pendingSelection.empty() &&
                         pendingIsCurrent(view.projection * view.view, shown.size());
  ScreenSelectionParams params;
  params.visibleOnly = options.visibleOnly;
  const Expected<std::vector<std::uint8_t>> selected =
      previewed ? Expected<std::vector<std::uint8_t>>(std::move(m_pendingSelection))
                : selectInPolygon(shown, m_lasso, view, params);
  m_lasso.clear();
  if (!selected) {
    error = "lasso: " + selected.error().message;
    return false;
  }
  std::vector<std::uint8_t> next = applySelection(kept(), shownToScan, *selected, options.deleteInside);
  if (next == kept()) return false;
  m_history.resize(m_current + 1);  // a new edit drops what could have been redone
  m_history.push_back(std::move(next));
  ++m_current;
  return true;
}

bool CleanTool::handleView(const Eigen::Vector4f& rect, const ScreenView& view, std::span<const SurfacePoint> shown,
                           std::span<const std::size_t> shownToScan, std::string& error,
                           const std::function<void(const std::string&)>& record) {
  bool over = false;
  const Eigen::Vector2d mouse = pointerInView(rect, over);
  bool applied = false;
  if (options.shape == LassoShape::Freehand) {
    if (trackFreehand(rect, m_lasso, m_drawing)) applied = apply(view, shown, shownToScan, error);
  } else if (over && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    m_lasso.push_back(mouse);
  }
  updatePending(view, shown);
  // The outline, and the polygon's Apply / Clear in the view's top left corner.
  drawLassoOutline(rect, m_lasso);
  if (options.shape == LassoShape::Polygon) {
    for (const Eigen::Vector2d& p : m_lasso)
      ImGui::GetForegroundDrawList()->AddCircleFilled(ImVec2(rect[0] + float(p.x()), rect[1] + float(p.y())), 7.0f,
                                                      kLassoColour);
    ImGui::SetNextWindowPos(ImVec2(rect[0] + 16.0f, rect[1] + 16.0f));  // top left: START / STOP are bottom right
    ImGui::Begin("Polygon", nullptr,
                 ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                     ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings);
    const bool ready = m_lasso.size() >= 3;
    if (!ready) ImGui::BeginDisabled();
    if (ImGui::Button("Apply polygon", ImVec2(220.0f, kButtonHeight))) applied = apply(view, shown, shownToScan, error);
    record("clean_apply_polygon");
    if (!ready) ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Clear corners", ImVec2(220.0f, kButtonHeight))) m_lasso.clear();
    record("clean_clear_corners");
    ImGui::End();
  }
  return applied;
}

}  // namespace skinlaser::app
