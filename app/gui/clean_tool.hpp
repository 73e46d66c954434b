#pragma once
// The Clean step: the operator deletes noisy or floating points with a lasso drawn on the 3D view (free
// hand, or a polygon tapped point by point), deleting inside or keeping only inside, through all depths or
// only what is visible; every edit can be undone and redone without limit, and the scan restored. The
// selection is the pipeline's pure selectInPolygon(), never GL picking. Points are never lost: the tool
// keeps which of the scan's points are kept, one mask per edit.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/screen_selection.hpp"

namespace skinlaser::app {

enum class LassoShape { Freehand, Polygon };

struct CleanOptions {
  LassoShape shape = LassoShape::Freehand;
  bool deleteInside = true;  ///< false: keep only what is inside
  bool visibleOnly = false;  ///< false: through all depths
};

/// The pointer in view pixels (top-left origin) of the view rectangle `rect` (left, top, width, height);
/// `over`: it is over the view and no panel takes it.
Eigen::Vector2d pointerInView(const Eigen::Vector4f& rect, bool& over);
/// Free-hand lasso input: a press over the view starts a stroke, moving adds samples a few pixels apart,
/// the release ends it. True when a stroke of three or more samples has just ended (left in `lasso`); a
/// shorter one is dropped.
bool trackFreehand(const Eigen::Vector4f& rect, std::vector<Eigen::Vector2d>& lasso, bool& drawing);
/// The lasso's outline over the view.
void drawLassoOutline(const Eigen::Vector4f& rect, std::span<const Eigen::Vector2d> lasso);

/// The kept-mask after one lasso: `selected` is over the shown points, `shownToScan` maps them to the scan's.
/// Pure.
std::vector<std::uint8_t> applySelection(const std::vector<std::uint8_t>& kept,
                                         std::span<const std::size_t> shownToScan,
                                         std::span<const std::uint8_t> selected, bool deleteInside);

class CleanTool {
 public:
  /// A new scan of `points` points: everything kept, no history.
  void reset(std::size_t points);
  const std::vector<std::uint8_t>& kept() const { return m_history[m_current]; }
  std::size_t keptCount() const;
  std::size_t edits() const { return m_current; }
  std::size_t historySize() const { return m_history.size(); }

  CleanOptions options;

  /// The panel's controls; true when the kept points changed (undo, redo, reset). `record` is called after
  /// each control with its name (the console notes where it is on screen).
  bool drawPanel(const std::function<void(const std::string&)>& record);
  /// Lasso input over the view's rectangle (pixels, top-left origin) and its outline; `shown` are the points
  /// drawn, in the frame `view` projects, `shownToScan` their indices in the scan. True when an edit was
  /// applied. `error` receives a selection error (a degenerate lasso); `record` as for drawPanel().
  bool handleView(const Eigen::Vector4f& rect, const ScreenView& view, std::span<const SurfacePoint> shown,
                  std::span<const std::size_t> shownToScan, std::string& error,
                  const std::function<void(const std::string&)>& record);

  /// While a polygon of three or more corners waits for Apply: one flag per shown point, set on the points
  /// the polygon would delete (inside it, or outside with Keep inside); empty otherwise. handleView()
  /// updates it when the corners, the options or the view change; the version counts the updates.
  const std::vector<std::uint8_t>& pendingDeletion() const { return m_pending; }
  std::size_t pendingVersion() const { return m_pendingVersion; }

 private:
  bool apply(const ScreenView& view, std::span<const SurfacePoint> shown, std::span<const std::size_t> shownToScan,
             std::string& error);

  std::vector<std::vector<std::uint8_t>> m_history{{}};
  std::size_t m_current = 0;
  void updatePending(const ScreenView& view, std::span<const SurfacePoint> shown);

  std::vector<Eigen::Vector2d> m_lasso;  ///< view pixels
  bool m_drawing = false;
  /// Whether m_pending was made from the lasso's corners, the options, this view and this many points.
  bool pendingIsCurrent(const Eigen::Matrix4d& viewProjection, std::size_t points) const;

  std::vector<std::uint8_t> m_pending;
  std::vector<std::uint8_t> m_pendingSelection;  ///< the polygon's selection behind m_pending (empty: it failed)
  std::size_t m_pendingVersion = 0;
  /// What m_pending was made from: corners, options, view.
  std::size_t m_pendingCorners = 0;
  CleanOptions m_pendingOptions;
  Eigen::Matrix4d m_pendingView = Eigen::Matrix4d::Zero();
  std::size_t m_pendingPoints = 0;
};

}  // namespace skinlaser::app
