// `skinlaser reconstruct --frames DIR --out cloud.ply`: the reconstruction of a recorded scan (frames with
// the camera pose T_B_C each, docs/recording_format.md): the face cropped in every frame, the views
// registered to the first (frontal) one and fused (pipeline/scan_reconstruction.hpp).
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "devices/rgbd_recording.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/scan_reconstruction.hpp"

namespace skinlaser::app {
namespace {

struct ReconstructOptions {
  std::string framesDir;
  std::string outPath;
  std::string modelPath = kDefaultLandmarkModel;
};

void runReconstruct(const ReconstructOptions& o) {
  auto playback = devices::RgbdPlayback::open(o.framesDir);
  if (!playback) throw std::runtime_error(playback.error().message);
  std::vector<CapturedView> views;
  for (std::size_t i = 0; i < (*playback)->frameCount(); ++i) {
    auto frame = (*playback)->grab(std::chrono::milliseconds(0));
    if (!frame) throw std::runtime_error(frame.error().message);
    if (!frame->T_B_C) {
      throw std::runtime_error("reconstruct: frame " + std::to_string(i) +
                               " has no camera pose T_B_C (a recording of a bare camera cannot be registered)");
    }
    views.push_back({std::move(frame->color), std::move(frame->depth), frame->K, *frame->T_B_C});
  }
  FaceLandmarkerParams lp;
  lp.modelPath = o.modelPath;
  auto landmarker = FaceLandmarker::create(lp);
  if (!landmarker) throw std::runtime_error(landmarker.error().message);
  auto scan = reconstructScan(views, *landmarker);
  if (!scan) throw std::runtime_error(scan.error().message);
  for (std::size_t i = 0; i < views.size(); ++i) std::printf("%s\n", describeView(*scan, i).c_str());
  if (auto w = writeCloud(o.outPath, scan->fused.cloud); !w) throw std::runtime_error(w.error().message);
  std::printf("%zu views -> %zu points -> %s (compute: crops %.2f s, registration and fusion %.2f s)\n", views.size(),
              scan->fused.cloud.size(), o.outPath.c_str(), scan->cropSeconds, scan->registerSeconds);
}

}  // namespace

void registerReconstructCommand(CLI::App& app) {
  auto o = std::make_shared<ReconstructOptions>();
  CLI::App* cmd = app.add_subcommand("reconstruct", "Register and fuse the views of a recorded scan into one cloud");
  cmd->add_option("--frames", o->framesDir, "recording folder (e.g. a scan's frames/)")->required();
  cmd->add_option("--out", o->outPath, "cloud to write (PLY: x, n, colour)")->required();
  cmd->add_option("--landmark-model", o->modelPath, "dlib's 68-point shape predictor")->capture_default_str();
  cmd->callback([o] { runReconstruct(*o); });
}

}  // namespace skinlaser::app
