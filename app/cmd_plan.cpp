// `skinlaser plan`: laser shots and tool poses over the selected regions of a segmented scan (or over a
// whole cloud as one custom region), written to plan.json (docs/plan_format.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/laser_params.hpp"
#include "pipeline/paper_spath.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/scan_frontal.hpp"
#include "pipeline/shot_plan.hpp"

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
  CellConfig config = defaultCellConfig();
  if (!options.configPath.empty()) {
    auto loaded = loadCellConfig(options.configPath);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config = *loaded;
  }
  LaserParams laser = config.laser.defaults;
  laser.spotDiameter = options.spotMm * 1e-3;
  laser.repetitionRate = options.rateHz;
  if (auto ok = validate(laser, config.laser.limits); !ok) throw std::runtime_error("plan: " + ok.error().message);

  ShotPlanParams params;
  if (options.pattern == "hex") {
    params.layout.pattern = ShotPattern::Hex;
  } else if (options.pattern == "s-path") {
    params.layout.pattern = ShotPattern::SPath;
  } else {
    throw std::runtime_error("plan: --pattern must be s-path or hex, got '" + options.pattern + "'");
  }
  params.layout.spotDiameter = laser.spotDiameter;
  params.repetitionRate = laser.repetitionRate;
  params.tool.T_E_L = config.endEffector.T_E_L;
  params.disksCrossSeams = options.acrossSeams;

  const std::vector<FaceRegion> requested = parseRegions(options.regions);  // checked before any file is read
  Cloud cloud;
  std::vector<FaceRegion> labels, regions;
  if (!options.scanDir.empty()) {
    const std::string segments = (std::filesystem::path(options.scanDir) / "segments.ply").string();
    if (!std::filesystem::exists(segments)) {
      throw std::runtime_error("plan: " + segments + " is missing (run: skinlaser segment --scan " + options.scanDir +
                               ")");
    }
    auto loaded = readCloud(segments);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    cloud = std::move(*loaded);
    if (cloud.labels.size() != cloud.points.size()) throw std::runtime_error("plan: " + segments + " has no labels");
    for (std::int32_t l : cloud.labels) {
      labels.push_back(l >= 1 && l <= 7 ? static_cast<FaceRegion>(l) : FaceRegion::None);
    }
    regions = requested;
  } else {
    if (options.regions != "all") throw std::runtime_error("plan: with --cloud the whole cloud is one region");
    auto loaded = readCloud(options.cloudPath);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    cloud = std::move(*loaded);
    labels.assign(cloud.points.size(), FaceRegion::Custom);
    regions = {FaceRegion::Custom};
  }
  if (!cloud.hasNormals) throw std::runtime_error("plan: the cloud has no normals (estimate them first)");

  auto plan = planShots(cloud.points, labels, regions, params);
  if (!plan) throw std::runtime_error("plan: " + plan.error().message);
  PlanJsonInfo info;
  info.pattern = params.layout.pattern;
  info.spotDiameter = laser.spotDiameter;
  info.repetitionRate = laser.repetitionRate;
  info.disksCrossSeams = options.acrossSeams;
  info.source = options.scanDir.empty() ? options.cloudPath : options.scanDir;
  // The paper's S-path through each region, seen from the scan's frontal camera, as its waypoints.
  if (params.layout.pattern == ShotPattern::SPath && !options.scanDir.empty()) {
    auto frontal = readScanFrontal(options.scanDir);
    if (!frontal) throw std::runtime_error(frontal.error().message);
    PaperSPathParams pp;
    pp.spotDiameter = laser.spotDiameter;
    pp.T_B_C = frontal->T_B_C;
    for (const RegionPlan& r : plan->regions) {
      std::vector<SurfacePoint> inside;
      for (std::size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] == r.region) inside.push_back(cloud.points[i]);
      }
      auto path = planPaperSPath(inside, pp);
      info.paperPaths.push_back(path ? std::move(*path) : PaperSPath{});
    }
  }
  if (auto w = writePlanJson(options.outPath, *plan, info); !w) throw std::runtime_error(w.error().message);

  std::size_t planned = 0;
  for (const RegionPlan& r : plan->regions) {
    if (r.error) {
      std::printf("%-12s error: %s\n", r.name.c_str(), r.error->message.c_str());
      continue;
    }
    ++planned;
    std::printf("%-12s %5zu shots  Phi %5.1f %%  overlap %.2f %%  unreachable %zu  %.1f s\n", r.name.c_str(),
                r.shots.size(), 100 * r.coverage.coveredFraction, 100 * r.coverage.overlapFraction, r.unreachable,
                r.treatmentTime);
  }
  std::printf("all          Phi %5.1f %%  overlap %.2f %%  (%s, spot %.1f mm, %.0f Hz, tool speed <= %.0f mm/s)\n",
              100 * plan->coverage.coveredFraction, 100 * plan->coverage.overlapFraction,
              toString(params.layout.pattern), options.spotMm, options.rateHz, 1e3 * laser.maxToolSpeed());
  std::printf("wrote %s\n", options.outPath.c_str());
  if (planned == 0) throw std::runtime_error("plan: no region could be planned");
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
  cmd->add_option("--config", options->configPath, "Cell configuration (TOML); default: the built-in cell");
  cmd->add_option("--out", options->outPath, "plan.json to write")->required();
  cmd->callback([options] { runPlan(*options); });
}

}  // namespace skinlaser::app
