// `skinlaser segment --scan DIR`: labels the scan's cloud with the seven face regions seen in its frontal
// view; writes DIR/segments.ply (the cloud with a per-point label) and DIR/regions.json.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "pipeline/scan_segmentation.hpp"

namespace skinlaser::app {
namespace {

struct SegmentOptions {
  std::string scanDir;
};

void runSegment(const SegmentOptions& options) {
  const std::filesystem::path dir(options.scanDir);
  auto scan = segmentScanFolder(dir);
  if (!scan) throw std::runtime_error(scan.error().message);
  if (auto w = writeSegments(dir, *scan); !w) throw std::runtime_error(w.error().message);
  const SegmentationResult& s = scan->segmentation;
  for (FaceRegion r : kFaceRegions) {
    const auto k = static_cast<std::size_t>(r);
    const auto& error = s.regionErrors[k];
    std::printf("%-12s %7zu points%s%s\n", toString(r), s.counts[k], error ? "  error: " : "",
                error ? error->message.c_str() : "");
  }
  const std::size_t labelled = labelledPoints(s);
  std::printf(
      "wrote %s and %s (%zu of %zu points labelled, %zu hidden in the frontal view, of them %zu seen edge-on; %zu "
      "in islands cut off from their region)\n",
      (dir / "segments.ply").c_str(), (dir / "regions.json").c_str(), labelled, scan->cloud.size(), s.hidden, s.edgeOn,
      s.islands);
  if (labelled == 0) throw std::runtime_error("segment: no point of the cloud falls in any face region");
}

}  // namespace

void registerSegmentCommand(CLI::App& app) {
  auto options = std::make_shared<SegmentOptions>();
  CLI::App* cmd = app.add_subcommand(
      "segment", "Label a scan's cloud with the seven face regions (docs/face_regions.md, docs/plan_format.md)");
  cmd->add_option("--scan", options->scanDir, "Scan folder with cloud.ply and scan.json (its frontal view)")
      ->required();
  cmd->callback([options] { runSegment(*options); });
}

}  // namespace skinlaser::app
