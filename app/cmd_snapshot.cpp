// `skinlaser snapshot`: renders a cloud or a mesh (default: the built-in head) to a PNG, headless; a
// segmented cloud coloured by region, a plan's shots and paths over it.
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "pipeline/assets.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/image.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/scan_frontal.hpp"
#include "pipeline/scan_segmentation.hpp"
#include "render/camera.hpp"
#include "render/plan_markers.hpp"
#include "render/region_colours.hpp"
#include "render/snapshot.hpp"

namespace skinlaser::app {
namespace {

struct SnapshotOptions {
  std::string cloudPath;
  std::string meshPath;
  std::string texturePath;
  bool flipV = false;
  std::string outPath;
  std::string size = "1280x800";
  float yawDeg = 0.0f;
  float pitchDeg = 0.0f;
  float pointSizePx = 0.0f;
  bool regions = false;
  std::string planPath;
};

// "WxH" with positive integers.
bool parseSize(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X')) return false;
  if (w <= 0 || h <= 0) return false;
  width = w;
  height = h;
  return true;
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

void runSnapshot(const SnapshotOptions& options) {
  render::SnapshotRequest request;
  if (!parseSize(options.size, request.width, request.height))
    throw std::runtime_error("--size must be WIDTHxHEIGHT, e.g. 1280x800; got '" + options.size + "'");
  request.yawDeg = options.yawDeg;
  request.pitchDeg = options.pitchDeg;
  request.pointSizePx = options.pointSizePx;

  const auto loadStart = std::chrono::steady_clock::now();
  Cloud cloud;
  TriangleMesh mesh;
  std::string input;
  if (!options.cloudPath.empty()) {
    input = options.cloudPath;
    auto loaded = readCloud(input);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    cloud = std::move(*loaded);
    request.cloud = &cloud;
    // A scan's cloud (its folder has scan.json) is shown as the frontal camera saw it.
    if (auto frontal = readScanFrontal(std::filesystem::path(input).parent_path().string())) {
      request.model = render::viewFromPose(frontal->T_B_C);
    }
    if (options.regions) {
      auto labels = regionLabelsOf(cloud, input);
      if (!labels) throw std::runtime_error("snapshot: " + labels.error().message);
      std::array<bool, 8> all;
      all.fill(true);
      render::colourByRegion(cloud, *labels, all);
    }
  } else {
    input = options.meshPath.empty() ? builtinHeadPath() : options.meshPath;
    MeshLoadOptions loadOptions;
    loadOptions.texturePath = options.texturePath;
    loadOptions.flipV = options.flipV;
    auto loaded = loadMesh(input, loadOptions);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    mesh = std::move(*loaded);
    request.mesh = &mesh;
  }
  TriangleMesh overlay;
  std::string planNote;
  if (!options.planPath.empty()) {
    auto plan = readPlanJson(options.planPath);
    if (!plan) throw std::runtime_error("snapshot: " + plan.error().message);
    overlay =
        render::planPreviewMesh(plan->plan, plan->info.spotDiameter, 0, std::nullopt, render::kSnapshotMarkerLift);
    request.overlay = &overlay;
    request.fitBox = render::planBounds(plan->plan, 0.01f);  // the treated skin fills the view
    planNote = ", plan of " + std::to_string(shotCount(plan->plan, false)) + " shots";
  }
  const double loadMs = millisecondsSince(loadStart);

  const auto renderStart = std::chrono::steady_clock::now();
  auto image = render::renderSnapshot(request);
  if (!image) throw std::runtime_error(image.error().message);
  const double renderMs = millisecondsSince(renderStart);

  if (auto written = writePng(options.outPath, *image); !written) throw std::runtime_error(written.error().message);
  std::printf("%s\n", options.outPath.c_str());
  std::printf("rendered %s (%s%s) at %dx%d in %.1f ms (load %.1f ms)\n", input.c_str(),
              request.cloud ? (std::to_string(cloud.size()) + " points").c_str()
                            : (std::to_string(mesh.triangles.size()) + " triangles").c_str(),
              planNote.c_str(), request.width, request.height, renderMs, loadMs);
}

}  // namespace

void registerSnapshotCommand(CLI::App& app) {
  auto options = std::make_shared<SnapshotOptions>();
  CLI::App* cmd = app.add_subcommand("snapshot", "Render a point cloud or a mesh to a PNG (headless OpenGL)");
  auto* cloudOption =
      cmd->add_option("--cloud", options->cloudPath, "Point cloud to render (.ply or .pcd)")->check(CLI::ExistingFile);
  auto* meshOption = cmd->add_option("--mesh", options->meshPath, "Mesh to render (.glb, .gltf, .obj, .ply...)")
                         ->check(CLI::ExistingFile);
  auto* textureOption = cmd->add_option("--texture", options->texturePath, "Colour texture for the mesh (PNG/JPEG)")
                            ->check(CLI::ExistingFile);
  auto* flipOption = cmd->add_flag("--flip-v", options->flipV, "Flip the mesh's texture coordinates vertically");
  auto* regionsOption =
      cmd->add_flag("--regions", options->regions, "Colour the cloud by its region labels (a segments.ply)");
  auto* planOption = cmd->add_option("--plan", options->planPath, "Draw this plan's shots and paths (plan.json)")
                         ->check(CLI::ExistingFile);
  regionsOption->needs(cloudOption);
  planOption->needs(cloudOption);
  cloudOption->excludes(meshOption);
  cloudOption->excludes(textureOption);
  cloudOption->excludes(flipOption);
  cmd->add_option("--out", options->outPath, "Output PNG")->required();
  cmd->add_option("--size", options->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--yaw", options->yawDeg, "Yaw in degrees (0 = front, > 0 towards the asset's +x side)")
      ->capture_default_str();
  cmd->add_option("--pitch", options->pitchDeg, "Pitch in degrees (> 0 = from above)")->capture_default_str();
  cmd->add_option("--point-size", options->pointSizePx, "Point diameter in pixels (0 = automatic)")
      ->capture_default_str();
  cmd->footer(
      "With neither --cloud nor --mesh, renders the built-in head. A cloud in a scan folder (with scan.json)\n"
      "is shown as the scan's frontal camera saw it.\n"
      "Lee Perry-Smith: --mesh LeePerrySmith.glb --texture Map-COL.jpg --flip-v");
  cmd->callback([options] { runSnapshot(*options); });
}

}  // namespace skinlaser::app
