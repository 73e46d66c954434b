#pragma once
// `skinlaser gui`'s options and its run, shared with `skinlaser demo` (which opens the console when there
// is a display).
#include <optional>
#include <string>

#include "pipeline/face_landmarks.hpp"

namespace skinlaser::app {

struct GuiOptions {
  std::string configPath;
  int portOffset = -1;
  bool noSim = false;
  std::string workDir = "skinlaser-sessions";
  std::string cloudPath;
  std::string modelPath = kDefaultLandmarkModel;
  std::string screenshot;
  int frames = 0;
  std::string stateFile;
  std::string size = "1280x800";
  int msaa = 0;  ///< window multisampling (render::WindowParams::samples)
  /// Benchmark: turn the view one degree per frame for this many frames, as fast as it draws (no vsync, no
  /// waiting for input), print the frame rate and quit. 0: off.
  int benchOrbitFrames = 0;
};

/// Runs the console until its window is closed (or SIGINT / SIGTERM). Returns why no window could be
/// opened (no display) before anything else was started, or nothing when it ran. Other failures throw.
std::optional<std::string> runGui(const GuiOptions& options);

}  // namespace skinlaser::app
