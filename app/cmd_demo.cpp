// `skinlaser demo`: the main job on the built-in simulated cell. With a display it opens the operator
// console (which starts a simulated cell of its own); without one (or with --headless) it says so and runs
// the same flow headless: start the simulated cell, scan the built-in head through the real UR driver and
// camera client, segment the seven regions, plan shots over all of them, and render a snapshot of each
// step. One progress line per step; the scan folder keeps everything (frames/, cloud.ply, scan.json,
// segments.ply, regions.json, plan.json, snapshots/).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "gui_command.hpp"
#include "interrupt.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/image.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/scan_segmentation.hpp"
#include "render/camera.hpp"
#include "render/plan_markers.hpp"
#include "render/region_colours.hpp"
#include "render/snapshot.hpp"
#include "sim/sim_cell.hpp"
#include "worker/plan_task.hpp"
#include "worker/scan_task.hpp"

namespace skinlaser::app {
namespace {

struct DemoOptions {
  std::string outDir = "skinlaser-demo";
  bool headless = false;
  int portOffset = -1;
};

using DemoClock = std::chrono::steady_clock;

double secondsSince(DemoClock::time_point start) {
  return std::chrono::duration<double>(DemoClock::now() - start).count();
}

void printLine(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

void writeSnapshot(const std::filesystem::path& path, render::SnapshotRequest request) {
  auto image = render::renderSnapshot(request);
  if (!image) throw std::runtime_error("demo: snapshot " + path.string() + ": " + image.error().message);
  if (auto w = writePng(path.string(), *image); !w) throw std::runtime_error("demo: " + w.error().message);
  printLine("      " + path.string());
}

void runHeadless(const DemoOptions& o) {
  const auto start = DemoClock::now();
  CellConfig config = defaultCellConfig();
  if (o.portOffset >= 0) config.sim.portOffset = o.portOffset;
  if (auto ok = validate(config); !ok) throw std::runtime_error("demo: " + ok.error().message);
  std::filesystem::create_directories(o.outDir);
  const std::filesystem::path dir = newScanFolder(o.outDir);

  printLine("[1/5] starting the simulated cell (built-in head), port offset " + std::to_string(config.sim.portOffset));
  sim::SimCellParams sp;
  sp.config = config;
  sp.portOffset = config.sim.portOffset;
  auto cell = sim::SimCell::start(sp);
  if (!cell) {
    throw std::runtime_error("demo: cannot start the simulated cell: " + cell.error().message +
                             " (another cell on these ports? try --port-offset N)");
  }

  printLine("[2/5] scanning the face into " + dir.string());
  ScanTaskParams scanParams;
  scanParams.config = config;
  scanParams.outDir = dir;
  // Ctrl-C cancels the scan: the robot stops and the program ends.
  const std::atomic<bool>& cancel = cancelOnInterrupt();
  auto scan = runScan(
      scanParams, [](const std::string& line) { printLine("      " + line); }, cancel);
  (*cell)->stop();  // the rest needs no device
  if (!scan) throw std::runtime_error("demo: " + scan.error().message);
  for (const std::string& w : scan->warnings) printLine("      warning: " + w);

  printLine("[3/5] segmenting the seven regions");
  auto segmented = segmentScanFolder(dir);
  if (!segmented) throw std::runtime_error("demo: " + segmented.error().message);
  if (auto w = writeSegments(dir, *segmented); !w) throw std::runtime_error("demo: " + w.error().message);
  const SegmentationResult& s = segmented->segmentation;
  std::string counts = "     ";
  for (FaceRegion r : kFaceRegions) {
    counts += std::string(" ") + toString(r) + " " + std::to_string(s.counts[static_cast<std::size_t>(r)]);
  }
  printLine(counts + " points");

  printLine("[4/5] planning shots over the seven regions (hexagonal layout, the cell's default laser setting)");
  PlanTaskParams planParams;
  planParams.config = config;
  planParams.laser = config.laser.defaults;
  planParams.pattern = ShotPattern::Hex;
  planParams.regions.assign(kFaceRegions.begin(), kFaceRegions.end());
  planParams.source = dir.string();
  planParams.T_B_C_frontal = segmented->frontal.T_B_C;
  auto planned = planRegions(segmented->cloud.points, s.labels, segmented->cloud.hasNormals, planParams);
  if (!planned) throw std::runtime_error("demo: " + planned.error().message);
  const std::filesystem::path planPath = dir / "plan.json";
  if (auto w = writePlanJson(planPath.string(), planned->plan, planned->info); !w)
    throw std::runtime_error("demo: " + w.error().message);
  for (const std::string& line : describePlan(*planned, planParams.laser)) printLine("      " + line);
  printLine("      " + planPath.string());

  printLine("[5/5] rendering a snapshot of each step headless (EGL)");
  const std::filesystem::path snapshots = dir / "snapshots";
  std::filesystem::create_directories(snapshots);
  render::SnapshotRequest request;
  request.model = render::viewFromPose(segmented->frontal.T_B_C);  // as the frontal camera saw the face
  request.cloud = &segmented->cloud;
  writeSnapshot(snapshots / "1_scan.png", request);
  Cloud byRegion = segmented->cloud;
  std::array<bool, 8> all;
  all.fill(true);
  render::colourByRegion(byRegion, s.labels, all);
  request.cloud = &byRegion;
  writeSnapshot(snapshots / "2_regions.png", request);
  // The plan over the skin as scanned, fitted to the treated skin.
  const TriangleMesh shots = render::planPreviewMesh(planned->plan, planParams.laser.spotDiameter, 0, std::nullopt,
                                                     render::kSnapshotMarkerLift);
  request.cloud = &segmented->cloud;
  request.overlay = &shots;
  request.fitBox = render::planBounds(planned->plan, 0.01f);
  writeSnapshot(snapshots / "3_plan.png", request);

  std::printf("demo done in %.1f s: %zu views, %zu points, %zu shots planned (%zu reachable); results in %s\n",
              secondsSince(start), scan->views, scan->points, shotCount(planned->plan, false),
              shotCount(planned->plan, true), dir.c_str());
}

void runDemo(const DemoOptions& o) {
  if (!o.headless) {
    const char* display = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    std::string reason = "no display (DISPLAY is not set)";
    if ((display && *display) || (wayland && *wayland)) {
      GuiOptions gui;
      gui.portOffset = o.portOffset;
      gui.workDir = o.outDir;
      printLine("demo: opening the operator console with a simulated cell of its own (close the window to end)");
      auto noWindow = runGui(gui);
      if (!noWindow) return;
      reason = *noWindow;
    }
    printLine("demo: " + reason + ": running the same flow headless");
  }
  runHeadless(o);
}

}  // namespace

void registerDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand(
      "demo", "The main job on the built-in simulated cell: the console, or without a display scan -> segment -> plan");
  cmd->add_option("--out", o->outDir, "folder the scans are written into")->capture_default_str();
  cmd->add_flag("--headless", o->headless, "run the flow headless even when there is a display");
  cmd->add_option("--port-offset", o->portOffset, "ports of the demo's simulated cell")->check(CLI::Range(0, 30000));
  cmd->callback([o] { runDemo(*o); });
}

}  // namespace skinlaser::app
