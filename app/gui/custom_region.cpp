#include "gui/custom_region.hpp"

#include <algorithm>

#include "gui/clean_tool.hpp"

namespace skinlaser::app {

std::vector<FaceRegion> withCustomRegion(std::span<const FaceRegion> labels, std::span<const std::uint8_t> custom) {
  std::vector<FaceRegion> out(labels.begin(), labels.end());
  for (std::size_t i = 0; i < out.size() && i < custom.size(); ++i) {
    if (custom[i]) out[i] = FaceRegion::Custom;
  }
  return out;
}

void CustomRegionTool::reset(std::size_t points) {
  m_mask.assign(points, 0);
  m_lasso.clear();
  m_armed = m_drawing = false;
}

void CustomRegionTool::arm(bool on) {
  m_armed = on;
  m_drawing = false;
  m_lasso.clear();
}

void CustomRegionTool::clear() {
  std::fill(m_mask.begin(), m_mask.end(), std::uint8_t{0});
}

std::size_t CustomRegionTool::count() const {
  return static_cast<std::size_t>(std::count(m_mask.begin(), m_mask.end(), std::uint8_t{1}));
}

bool CustomRegionTool::handleView(const Eigen::Vector4f& rect, const ScreenView& view,
                                  std::span<const SurfacePoint> shown, std::span<const std::size_t> shownToScan,
                                  std::string& error) {
  if (!m_armed) return false;
  bool changed = false;
  if (trackFreehand(rect, m_lasso, m_drawing)) {
    ScreenSelectionParams params;
    params.visibleOnly = true;  // the skin the operator sees, not the back of the head behind it
    auto selected = selectInPolygon(shown, m_lasso, view, params);
    m_lasso.clear();
    if (!selected) {
      error = "custom region: " + selected.error().message;
    } else if (std::none_of(selected->begin(), selected->end(), [](std::uint8_t s) { return s != 0; })) {
      error = "custom region: the loop holds no point of the face; draw it around the skin to treat";
    } else {
      std::vector<std::uint8_t> next(m_mask.size(), 0);
      for (std::size_t i = 0; i < selected->size() && i < shownToScan.size(); ++i) {
        if ((*selected)[i] && shownToScan[i] < next.size()) next[shownToScan[i]] = 1;
      }
      changed = next != m_mask;
      m_mask = std::move(next);
      m_armed = false;
    }
  }
  drawLassoOutline(rect, m_lasso);
  return changed;
}

}  // namespace skinlaser::app
