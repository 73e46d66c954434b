// `skinlaser segment --scan DIR`: labels the scan's cloud with the seven face regions seen in its frontal
// view; writes DIR/segments.ply (the cloud with a per-point label) and DIR/regions.json.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/scan_frontal.hpp"

namespace skinlaser::app {
namespace {

struct SegmentOptions {
  std::string scanDir;
};

void runSegment(const SegmentOptions& options) {
  const std::filesystem::path dir(options.scanDir);
  auto cloud = readCloud((dir / "cloud.ply").string());
  if (!cloud) throw std::runtime_error(cloud.error().message);
  auto frontal = readScanFrontal(options.scanDir);
  if (!frontal) throw std::runtime_error(frontal.error().message);
  FrontalView view;
  view.intrinsics = frontal->intrinsics;
  view.T_W_C = frontal->T_B_C;
  auto segmented = segmentFace(cloud->points, frontal->landmarks, view);
  if (!segmented) throw std::runtime_error("segment: " + segmented.error().message);

  Cloud out = *cloud;
  out.labels.assign(out.points.size(), 0);
  for (std::size_t i = 0; i < out.points.size(); ++i) out.labels[i] = static_cast<std::int32_t>(segmented->labels[i]);
  const std::string segmentsPath = (dir / "segments.ply").string();
  if (auto w = writeCloud(segmentsPath, out); !w) throw std::runtime_error(w.error().message);

  nlohmann::json regions = nlohmann::json::array();
  std::size_t labelled = 0;
  for (FaceRegion r : kFaceRegions) {
    const auto k = static_cast<std::size_t>(r);
    const auto& error = segmented->regionErrors[k];
    regions.push_back({{"label", static_cast<int>(r)},
                       {"name", toString(r)},
                       {"points", segmented->counts[k]},
                       {"error", error ? nlohmann::json(error->message) : nlohmann::json(nullptr)}});
    labelled += segmented->counts[k];
    std::printf("%-12s %7zu points%s%s\n", toString(r), segmented->counts[k], error ? "  error: " : "",
                error ? error->message.c_str() : "");
  }
  const nlohmann::json root = {{"format", "skinlaser-regions"},
                               {"version", 1},
                               {"segments", "segments.ply"},
                               {"points", out.points.size()},
                               {"hidden", segmented->hidden},
                               {"edge_on", segmented->edgeOn},
                               {"regions", regions}};
  const std::string regionsPath = (dir / "regions.json").string();
  if (auto w = writeFileAtomic(regionsPath, root.dump(1) + "\n"); !w) throw std::runtime_error(w.error().message);
  std::printf(
      "wrote %s and %s (%zu of %zu points labelled, %zu hidden in the frontal view, of them %zu seen edge-on)\n",
      segmentsPath.c_str(), regionsPath.c_str(), labelled, out.points.size(), segmented->hidden, segmented->edgeOn);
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
