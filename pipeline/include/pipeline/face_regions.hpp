#pragma once
// The seven treatment regions of the face (paper section III-B) and the segmentation of a reconstructed
// cloud into them. Each region is a polygon through dlib's 68 landmarks of the frontal view (the ONE table
// below, faceRegionTable()); the forehead, which the 68 points do not cover, is the band above the brows.
// Eyes, brows and lips lie outside every polygon. Every 3D point is projected with K [R|t] of the frontal
// view (paper eq. 4) and tested against the polygons by ray casting; a point hidden in that view (behind
// the surface the camera sees, e.g. the back of the head or under the chin, or facing away from the
// camera) gets no label. Left and right are the patient's: the patient's left cheek is on the image's right.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

enum class FaceRegion : std::uint8_t {
  None = 0,
  LeftCheek = 1,
  LeftJaw = 2,
  RightCheek = 3,
  RightJaw = 4,
  Forehead = 5,
  Nose = 6,
  UpperLip = 7,
  Custom = 8,  ///< drawn by the operator (selectInPolygon) or a whole cloud; never produced by segmentFace
};
/// Labels a point can carry: None, the seven regions and Custom (arrays indexed by FaceRegion value).
inline constexpr std::size_t kRegionLabelCount = 9;
inline constexpr std::array<FaceRegion, 7> kFaceRegions = {
    FaceRegion::LeftCheek, FaceRegion::LeftJaw, FaceRegion::RightCheek, FaceRegion::RightJaw,
    FaceRegion::Forehead,  FaceRegion::Nose,    FaceRegion::UpperLip};

/// "left_cheek", "left_jaw", "right_cheek", "right_jaw", "forehead", "nose", "upper_lip", "custom" ("none").
const char* toString(FaceRegion region);
std::optional<FaceRegion> parseFaceRegion(std::string_view name);

/// One row of the region table: the polygon's landmarks (0-based iBUG indices) in order around it.
struct FaceRegionOutline {
  FaceRegion region = FaceRegion::None;
  std::vector<int> landmarks;
  const char* rule = "";  ///< how the polygon is built from them
};
/// The table, in kFaceRegions order. A point on a shared edge belongs to the first region listed.
const std::array<FaceRegionOutline, 7>& faceRegionTable();

struct FaceRegionParams {
  /// Forehead band height as a fraction of the nasion (27) to chin (8) distance.
  double foreheadHeight = 0.45;
  /// Gap between the brows and the forehead band, as a fraction of the distance between the eye centres.
  double browMargin = 0.12;
};

/// The polygon of one region in image pixels. Fails on non-finite or degenerate landmarks (a polygon
/// with almost no area, or landmarks out of their anatomical order).
Expected<std::vector<Eigen::Vector2d>> faceRegionPolygon(FaceRegion region, const Landmarks2d& landmarks,
                                                         const FaceRegionParams& params = {});

/// Even-odd ray casting.
bool insidePolygon(std::span<const Eigen::Vector2d> polygon, const Eigen::Vector2d& p);

/// insidePolygon for many points against one polygon: its edges are bucketed into horizontal bands, and a
/// test looks only at the edges whose height spans the point's band (a free-hand lasso of a hundred corners
/// has two to four there). The same arithmetic on the same edges: the result equals insidePolygon's.
class PolygonBands {
 public:
  explicit PolygonBands(std::span<const Eigen::Vector2d> polygon);
  bool inside(const Eigen::Vector2d& p) const;

 private:
  std::vector<Eigen::Vector2d> m_vertices;
  double m_lo = 0, m_hi = 0, m_bandHeight = 1;
  std::vector<std::uint32_t> m_bandStart;  ///< m_edges[m_bandStart[b] .. m_bandStart[b + 1]) span band b
  std::vector<std::uint32_t> m_edges;      ///< edge i runs from vertex i to vertex i - 1 (wrapping)
};

/// The frontal view the landmarks were found in: intrinsics and the camera pose in the cloud's frame.
struct FrontalView {
  CameraIntrinsics intrinsics;
  Pose T_W_C = Pose::Identity();  ///< camera in the frame of the cloud (B for a scan)
};

struct SegmentationParams {
  FaceRegionParams regions;
  /// m: a point farther than this behind the nearest surface seen in its cell is hidden, beyond the depth
  /// its own surface spans across the cell at its angle to the view (so skin seen at a grazing angle is not
  /// hidden by itself; what is hidden behind the face lies centimetres back)
  double depthTolerance = 0.004;
  int depthCell = 2;  ///< px: size of the z-buffer cells built from the cloud itself
  /// rad: skin whose normal turns farther than this from the ray to the camera is seen edge-on and left
  /// unlabelled: the landmarks cannot bound it (at the face's silhouette a few pixels hold the whole side of
  /// the head back to the ear). Points without a normal are not judged by it.
  double maxViewAngle = 75.0 * 3.14159265358979323846 / 180.0;
  /// m: near the largest view angle a point's view angle is judged by the mean over the visible points in
  /// the 2 x 2 x 2 cubes this wide nearest it (about this far around it on the skin), so that a scan's
  /// normal noise does not speckle the labels along the face's sides, leaving fringes that no shot fits
  /// in; 0: each point by its own normal.
  double viewAngleRadius = 0.0025;
  /// Pieces of a region cut off from its largest piece (neighbours within cubes of islandCube, m, count as
  /// joined) that hold fewer than smallestIsland times its points get no label: a stray point on the ear
  /// inside the cheek's polygon, islands along the face's sides. smallestIsland 0: every piece kept.
  double islandCube = 0.004;
  double smallestIsland = 0.1;
};

struct SegmentationResult {
  std::vector<FaceRegion> labels;                        ///< one per input point
  std::array<std::size_t, 8> counts{};                   ///< points per region, indexed by the FaceRegion value
  std::array<std::optional<Error>, 8> regionErrors;      ///< a region that could not be built (others still labelled)
  std::size_t hidden = 0;                                ///< points not visible in the frontal view
  std::size_t edgeOn = 0;                                ///< of those, points seen beyond maxViewAngle
  std::size_t islands = 0;                               ///< points left unlabelled as small islands
  std::array<std::vector<Eigen::Vector2d>, 8> polygons;  ///< in pixels, for display
};

/// Labels every point; fails only when nothing can be labelled (no finite point, invalid intrinsics, or
/// no region polygon could be built).
Expected<SegmentationResult> segmentFace(std::span<const SurfacePoint> points, const Landmarks2d& landmarks,
                                         const FrontalView& view, const SegmentationParams& params = {});

}  // namespace skinlaser
