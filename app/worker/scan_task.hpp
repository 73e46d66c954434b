#pragma once
// The scan task of the worker layer (paper section III-A, end to end): it drives the robot through the
// real UR driver and captures through the configured camera (the simulated cell's or a real one), then
// runs the pure reconstruction steps.
//   1. power on, start the control program, joint move to the scan's start pose (scan.start_joints_rad);
//   2. capture; find the face (dlib) and its pose from the eyes (eqs. 1-2); T_B_F = T_B_E T_E_C T_C_F;
//   3. plan the viewpoints around T_B_F (reach, joint limits, singularities checked; unreachable skipped);
//   4. at each: joint move, let the camera settle, capture, T_B_C = T_B_E (measured) T_E_C; write the frame;
//   5. back to the start pose, stop the program; crop, register and fuse (scan_reconstruction.hpp);
//   6. write DIR/frames/ (docs/recording_format.md), DIR/cloud.ply and DIR/scan.json.
// One progress line per step and viewpoint goes to `progress` (from the task's thread). `cancel` is
// polled between steps and during moves: the robot is stopped, the program ended, nothing more written.
// The UI never calls this on its own thread.
#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/cell_config.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/scan_reconstruction.hpp"
#include "pipeline/scan_viewpoints.hpp"

namespace skinlaser::app {

struct ScanTaskParams {
  CellConfig config;  ///< robot, camera, hand-eye (end_effector), scan; sim.port_offset reaches a simulator
  std::filesystem::path outDir;
  FaceLandmarkerParams landmarker;
  ScanReconstructionParams reconstruction;
  int settleFrames = 2;  ///< frames dropped after a move (they may have been exposed while it moved)
};

struct ScanSummary {
  std::filesystem::path cloudPath, scanJsonPath, framesDir;
  std::size_t views = 0, skipped = 0, points = 0;
  double motionSeconds = 0;   ///< robot moves and camera settling
  double computeSeconds = 0;  ///< face, pose, viewpoints, crop, registration, fusion, files
  double registrationSeconds = 0;
  std::vector<std::string> warnings;  ///< views kept at the robot's pose, faces not detected, ...
};

using ProgressSink = std::function<void(const std::string& line)>;

/// A folder that does not exist yet under `work`, named by the local time: scan-20261216-142501 (a suffix
/// -2, -3, ... when that exists).
std::filesystem::path newScanFolder(const std::filesystem::path& work);

/// Errors carry the step: "scan: robot: ...", "scan: camera: ...", "scan: start view: no face ...",
/// "scan: cancelled". An existing DIR/frames with frames in it is refused before the robot moves.
Expected<ScanSummary> runScan(const ScanTaskParams& params, const ProgressSink& progress,
                              const std::atomic<bool>& cancel);

}  // namespace skinlaser::app
