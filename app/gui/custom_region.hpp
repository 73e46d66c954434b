#pragma once
// The Regions step's custom region: the operator loops a finger around any patch of skin on the 3D view;
// the points inside the loop that the view shows (selectInPolygon with visibleOnly, the pipeline's pure
// function, as the Clean step's lasso) become the custom region, planned like the seven. A new loop
// replaces the region; a custom point leaves the face region it was in.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/screen_selection.hpp"

namespace skinlaser::app {

/// The scan's labels with the custom region over them: `custom` (one per scan point, 1 = in the region)
/// makes a point FaceRegion::Custom; the others keep theirs. Pure.
std::vector<FaceRegion> withCustomRegion(std::span<const FaceRegion> labels, std::span<const std::uint8_t> custom);

class CustomRegionTool {
 public:
  /// A new scan of `points` points: no custom region, not drawing.
  void reset(std::size_t points);
  /// While armed, a loop drawn on the view makes the region.
  bool armed() const { return m_armed; }
  void arm(bool on);
  void clear();
  const std::vector<std::uint8_t>& mask() const { return m_mask; }  ///< over the scan's points
  std::size_t count() const;

  /// Lasso input over the view's rectangle while armed (see CleanTool::handleView). True when the region
  /// changed; a loop around no shown point leaves it as it was and says so in `error`.
  bool handleView(const Eigen::Vector4f& rect, const ScreenView& view, std::span<const SurfacePoint> shown,
                  std::span<const std::size_t> shownToScan, std::string& error);

 private:
  std::vector<std::uint8_t> m_mask;
  std::vector<Eigen::Vector2d> m_lasso;
  bool m_armed = false, m_drawing = false;
};

}  // namespace skinlaser::app
