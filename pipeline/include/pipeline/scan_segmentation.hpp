#pragma once
// A scan folder's segmentation (paper section III-B): its fused cloud (cloud.ply) labelled with the seven
// regions seen in its frontal view (scan.json), and the files that keep it: segments.ply (the cloud with a
// label per point) and regions.json (points and errors per region; docs/plan_format.md).
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/scan_frontal.hpp"

namespace skinlaser {

struct SegmentedScan {
  Cloud cloud;  ///< cloud.ply as read
  ScanFrontal frontal;
  SegmentationResult segmentation;  ///< a label per point of `cloud`
};

/// Segments `points` (in B) with the regions the frontal view's landmarks outline.
Expected<SegmentationResult> segmentWithFrontal(std::span<const SurfacePoint> points, const ScanFrontal& frontal,
                                                const SegmentationParams& params = {});

/// Reads `dir`/cloud.ply and the frontal view of `dir`/scan.json and segments the cloud. Errors name the
/// file (missing, corrupt) or say why nothing could be labelled.
Expected<SegmentedScan> segmentScanFolder(const std::filesystem::path& dir, const SegmentationParams& params = {});

/// Writes `dir`/segments.ply and `dir`/regions.json (each through a temporary file and a rename).
Expected<void> writeSegments(const std::filesystem::path& dir, const SegmentedScan& scan);

/// Points labelled with any of the seven regions.
std::size_t labelledPoints(const SegmentationResult& segmentation);

/// Labels of a cloud read from segments.ply (FaceRegion values; anything else is None). Fails when the
/// cloud carries no label per point.
Expected<std::vector<FaceRegion>> regionLabelsOf(const Cloud& cloud, const std::string& what);

}  // namespace skinlaser
