// `skinlaser plan`: laser shots and tool poses over the selected regions of a segmented scan (or over a
// whole cloud as one custom region), written to plan.json (docs/plan_format.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cell_config_option.hpp"
#include "commands.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/scan_frontal.hpp"
#include "pipeline/scan_segmentation.hpp"
#include "worker/plan_task.hpp"

namespace skinlaser::app {
namespace {

struct PlanOptions {
  std::string scanDir;
  std::string cloudPath;
  std::string regions = "all";
  std::string pattern = "hex";
  double spotMm = 4.0;
  double rateHz = 10.0;
  bool acrossSeams = false;
  bool paperRoll = false;
  std::string configPath;
  std::string outPath;
};

std::vector<FaceRegion> parseRegions(const std::string& text) {
  if (text == "all") return {kFaceRegions.begin(), kFaceRegions.end()};
  std::vector<FaceRegion> out;
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    const auto r = parseFaceRegion(name);
    if (!r || *r == FaceRegion::Custom) {
      throw std::runtime_error(
          "plan: unknown region '" + name +
          "' (all, or a list of left_cheek,left_jaw,right_cheek,right_jaw,forehead,nose,upper_lip)");
    }
    out.push_back(*r);
  }
  if (out.empty()) throw std::runtime_error("plan: --regions lists no region");
  return out;
}

void runPlan(const PlanOptions& options) {
  if (options.scanDir.empty() == options.cloudPath.empty()) {
    throw std::runtime_error("plan: give exactly one of --scan DIR and --cloud FILE");
  }
  PlanTaskParams params;
  params.config = cellConfigOption(options.configPath);
  params.laser = params.config.laser.defaults;
  params.laser.spotDiameter = options.spotMm * 1e-3;
  params.laser.repetitionRate = options.rateHz;
  if (auto ok = validate(params.laser, params.config.laser.limits); !ok)
    throw std::runtime_error("plan: " + ok.error().message);
  if (options.pattern == "hex") {
    params.pattern = ShotPattern::Hex;
  } else if (options.pattern == "s-path") {
    params.pattern = ShotPattern::SPath;
  } else {
    throw std::runtime_error("plan: --pattern must be s-path or hex, got '" + options.pattern + "'");
  }
  params.disksCrossSeams = options.acrossSeams;
  params.paperRoll = options.paperRoll;

  const std::vector<FaceRegion> requested = parseRegions(options.regions);  // checked before any file is read
  Cloud cloud;
  std::vector<FaceRegion> labels;
  if (!options.scanDir.empty()) {
    const std::string segments = (std::filesystem::path(options.scanDir) / "segments.ply").string();
    if (!std::filesystem::exists(segments)) {
      throw std::runtime_error("plan: " + segments + " is missing (run: skinlaser segment --scan " + options.scanDir +
                               ")");
    }
    auto loaded = readCloud(segments);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    cloud = std::move(*loaded);
    auto l = regionLabelsOf(cloud, segments);
    if (!l) throw std::runtime_error("plan: " + l.error().message);
    labels = std::move(*l);
    params.regions = requested;
    params.source = options.scanDir;
    // The paper's S-path through each region is seen from the scan's frontal camera.
    if (params.pattern == ShotPattern::SPath) {
      auto frontal = readScanFrontal(options.scanDir);
      if (!frontal) throw std::runtime_error(frontal.error().message);
      params.T_B_C_frontal = frontal->T_B_C;
    }
  } else {
    if (options.regions != "all") throw std::runtime_error("plan: with --cloud the whole cloud is one region");
    auto loaded = readCloud(options.cloudPath);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    cloud = std::move(*loaded);
    labels.assign(cloud.points.size(), FaceRegion::Custom);
    params.regions = {FaceRegion::Custom};
    params.source = options.cloudPath;
  }

  auto planned = planRegions(cloud.points, labels, cloud.hasNormals, params);
  if (!planned) throw std::runtime_error(planned.error().message);
  if (auto w = writePlanJson(options.outPath, planned->plan, planned->info); !w)
    throw std::runtime_error(w.error().message);
  for (const std::string& line : describePlan(*planned, params.laser)) std::printf("%s\n", line.c_str());
  std::printf("wrote %s\n", options.outPath.c_str());
}

}  // namespace

void registerPlanCommand(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan laser shots and tool poses (plan.json, docs/plan_format.md)");
  cmd->add_option("--scan", options->scanDir, "Scan folder segmented by `skinlaser segment`");
  cmd->add_option("--cloud", options->cloudPath, "A cloud (PLY/PCD with normals, base frame) planned as one region");
  cmd->add_option("--regions", options->regions, "all, or a comma-separated list (e.g. forehead,nose)")
      ->capture_default_str();
  cmd->add_option("--pattern", options->pattern, "s-path (the paper's) or hex")->capture_default_str();
  cmd->add_option("--spot-mm", options->spotMm, "Laser spot diameter, mm")->capture_default_str();
  cmd->add_option("--rate-hz", options->rateHz, "Pulse repetition rate, Hz")->capture_default_str();
  cmd->add_flag("--across-seams", options->acrossSeams,
                "Let disks reach over a seam into another selected region (never off the selection)");
  cmd->add_flag("--paper-roll", options->paperRoll,
                "Keep the paper's tool roll about the beam at every shot, even where the TOF sensors would then read "
                "outside the operation zone (the laser would not fire there)");
  cmd->add_option("--config", options->configPath, "Cell configuration (TOML); default: the built-in cell");
  cmd->add_option("--out", options->outPath, "plan.json to write")->required();
  cmd->callback([options] { runPlan(*options); });
}

}  // namespace skinlaser::app
