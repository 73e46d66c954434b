#include "pipeline/scan_segmentation.hpp"

#include <nlohmann/json.hpp>

#include "pipeline/cloud_io.hpp"

namespace skinlaser {

Expected<SegmentationResult> segmentWithFrontal(std::span<const SurfacePoint> points, const ScanFrontal& frontal,
                                                const SegmentationParams& params) {
  FrontalView view;
  view.intrinsics = frontal.intrinsics;
  view.T_W_C = frontal.T_B_C;
  auto segmented = segmentFace(points, frontal.landmarks, view, params);
  if (!segmented) return makeError(segmented.error().code, "segment: " + segmented.error().message);
  return segmented;
}

Expected<SegmentedScan> segmentScanFolder(const std::filesystem::path& dir, const SegmentationParams& params) {
  auto cloud = readCloud((dir / "cloud.ply").string());
  if (!cloud) return tl::unexpected(cloud.error());
  auto frontal = readScanFrontal(dir.string());
  if (!frontal) return tl::unexpected(frontal.error());
  auto segmented = segmentWithFrontal(cloud->points, *frontal, params);
  if (!segmented) return tl::unexpected(segmented.error());
  return SegmentedScan{std::move(*cloud), *frontal, std::move(*segmented)};
}

std::size_t labelledPoints(const SegmentationResult& segmentation) {
  std::size_t n = 0;
  for (FaceRegion r : kFaceRegions) n += segmentation.counts[static_cast<std::size_t>(r)];
  return n;
}

Expected<void> writeSegments(const std::filesystem::path& dir, const SegmentedScan& scan) {
  const SegmentationResult& s = scan.segmentation;
  if (s.labels.size() != scan.cloud.size())
    return makeError(ErrorCode::InvalidArgument, "segments: labels and cloud differ in size");
  Cloud out = scan.cloud;
  out.labels.assign(out.points.size(), 0);
  for (std::size_t i = 0; i < out.points.size(); ++i) out.labels[i] = static_cast<std::int32_t>(s.labels[i]);
  if (auto w = writeCloud((dir / "segments.ply").string(), out); !w) return w;

  nlohmann::json regions = nlohmann::json::array();
  for (FaceRegion r : kFaceRegions) {
    const auto k = static_cast<std::size_t>(r);
    regions.push_back(
        {{"label", static_cast<int>(r)},
         {"name", toString(r)},
         {"points", s.counts[k]},
         {"error", s.regionErrors[k] ? nlohmann::json(s.regionErrors[k]->message) : nlohmann::json(nullptr)}});
  }
  const nlohmann::json root = {{"format", "skinlaser-regions"}, {"version", 1},       {"segments", "segments.ply"},
                               {"points", out.points.size()},   {"hidden", s.hidden}, {"edge_on", s.edgeOn},
                               {"islands", s.islands},          {"regions", regions}};
  return writeFileAtomic((dir / "regions.json").string(), root.dump(1) + "\n");
}

Expected<std::vector<FaceRegion>> regionLabelsOf(const Cloud& cloud, const std::string& what) {
  if (cloud.labels.size() != cloud.points.size())
    return makeError(ErrorCode::InvalidArgument, what + " has no region label per point (run `skinlaser segment`)");
  std::vector<FaceRegion> labels;
  labels.reserve(cloud.labels.size());
  for (std::int32_t l : cloud.labels)
    labels.push_back(l >= 1 && l <= 7 ? static_cast<FaceRegion>(l) : FaceRegion::None);
  return labels;
}

}  // namespace skinlaser
