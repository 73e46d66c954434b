// `skinlaser scan --out DIR`: scans the face with the robot and camera of the cell configuration (by default
// the simulated cell, which `skinlaser sim` runs) and reconstructs it: DIR/frames/, DIR/cloud.ply,
// DIR/scan.json (worker/scan_task.hpp). Ctrl-C cancels: the robot stops and the program ends.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cell_config_option.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "pipeline/cell_config.hpp"
#include "worker/scan_task.hpp"

namespace skinlaser::app {
namespace {

struct ScanOptions {
  std::string outDir;
  std::string configPath;
  std::string modelPath = kDefaultLandmarkModel;
  int viewpoints = 0;
  double phiDeg = 0;
  int portOffset = -1;
};

void runScanCommand(const ScanOptions& o) {
  ScanTaskParams params;
  params.config = cellConfigOption(o.configPath, o.portOffset);
  if (o.viewpoints != 0) params.config.scan.viewpoints = o.viewpoints;
  if (o.phiDeg != 0) params.config.scan.angle = o.phiDeg * std::numbers::pi / 180.0;
  if (auto ok = validate(params.config); !ok) throw std::runtime_error("scan: " + ok.error().message);
  params.outDir = o.outDir;
  params.landmarker.modelPath = o.modelPath;

  const std::atomic<bool>& cancel = cancelOnInterrupt();
  auto summary = runScan(
      params,
      [](const std::string& line) {
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
      },
      cancel);
  if (!summary) throw std::runtime_error(summary.error().message);
  for (const std::string& w : summary->warnings) std::printf("warning: %s\n", w.c_str());
  std::printf(
      "scan done: %zu views (%zu skipped), %zu points -> %s, %s, %s/\n"
      "time: robot and camera %.1f s, compute %.2f s (registration and fusion %.2f s)\n",
      summary->views, summary->skipped, summary->points, summary->cloudPath.c_str(), summary->scanJsonPath.c_str(),
      summary->framesDir.c_str(), summary->motionSeconds, summary->computeSeconds, summary->registrationSeconds);
}

}  // namespace

void registerScanCommand(CLI::App& app) {
  auto o = std::make_shared<ScanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scan", "Scan the face from several viewpoints with the cell's robot and camera and reconstruct it");
  cmd->add_option("--out", o->outDir, "scan folder to write (frames/, cloud.ply, scan.json)")->required();
  cmd->add_option("--viewpoints", o->viewpoints, "N_v, the frontal one included (default: scan.viewpoints)")
      ->check(CLI::Range(1, 9));
  cmd->add_option("--phi", o->phiDeg, "degrees between viewpoints (default: scan.angle_rad)")
      ->check(CLI::Range(0.5, 45.0));
  cmd->add_option("--port-offset", o->portOffset, "reach a simulator started with the same --port-offset")
      ->check(CLI::Range(0, 30000));
  cmd->add_option("--config", o->configPath, "cell configuration (TOML); default: the built-in simulated cell");
  cmd->add_option("--landmark-model", o->modelPath, "dlib's 68-point shape predictor")->capture_default_str();
  cmd->callback([o] { runScanCommand(*o); });
}

}  // namespace skinlaser::app
