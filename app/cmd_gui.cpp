// `skinlaser gui`: the operator console in a window (gui/console.hpp). By default it starts a simulated
// cell of its own (built-in head) and scans against it; --no-sim drives the robot and camera of the
// configuration instead. Without a display it says so (`skinlaser demo` runs the flow headless).
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cell_config_option.hpp"
#include "commands.hpp"
#include "gui/console.hpp"
#include "gui_command.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/image.hpp"
#include "render/window.hpp"
#include "sim/sim_cell.hpp"

namespace skinlaser::app {
namespace {

void writeState(const std::string& path, const std::string& text) {
  if (path.empty()) return;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << text;
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace

std::optional<std::string> runGui(const GuiOptions& o) {
  ConsoleParams params;
  params.config = cellConfigOption(o.configPath, o.portOffset);
  if (auto ok = validate(params.config); !ok) throw std::runtime_error("gui: " + ok.error().message);
  params.workDir = o.workDir;
  params.landmarkModel = o.modelPath;
  if (!o.cloudPath.empty()) params.openCloud = o.cloudPath;

  // The window first: without a display nothing else is started.
  render::WindowParams wp;
  if (std::sscanf(o.size.c_str(), "%dx%d", &wp.width, &wp.height) != 2 || wp.width < 640 || wp.height < 480 ||
      wp.width > 8192 || wp.height > 8192) {
    throw std::runtime_error("gui: --size must be WIDTHxHEIGHT, at least 640x480: " + o.size);
  }
  const bool bench = o.benchOrbitFrames > 0;
  wp.vsync = !bench;
  wp.samples = o.msaa;
  auto window = render::Window::create(wp);
  if (!window) return window.error().message;

  std::unique_ptr<sim::SimCell> cell;
  if (o.noSim) {
    params.cellDescription =
        "the robot and camera of " + (o.configPath.empty() ? "the built-in configuration" : o.configPath);
  } else {
    sim::SimCellParams sp;
    sp.config = params.config;
    sp.portOffset = params.config.sim.portOffset;
    auto started = sim::SimCell::start(sp);
    if (!started) {
      throw std::runtime_error("gui: cannot start the simulated cell: " + started.error().message +
                               " (another cell on these ports? try --port-offset N)");
    }
    cell = std::move(*started);
    params.simulatedTofDevices = cell->tofDevices();
    params.cellDescription = "simulated cell (built-in head), port offset " + std::to_string(sp.portOffset);
  }
  std::printf("gui: %s; %s\n", (*window)->description().c_str(), params.cellDescription.c_str());
  std::fflush(stdout);

  // SIGINT / SIGTERM close the window as its close button does.
  static std::atomic<bool> s_quit{false};
  struct sigaction action {};
  action.sa_handler = [](int) { s_quit.store(true); };
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);

  Console console(params);
  const Eigen::Vector4f background(0.11f, 0.12f, 0.14f, 1.0f);
  constexpr int kBenchWarmUp = 10;
  std::vector<double> frameSeconds;
  auto previousSwap = std::chrono::steady_clock::now();
  for (int frame = 0; !(*window)->shouldClose() && !s_quit.load(); ++frame) {
    // Idle, the console waits for input up to a frame's time (30 Hz); the benchmark never waits.
    (*window)->pollEvents(bench ? 0.0 : 1.0 / 30.0);
    const auto workStart = std::chrono::steady_clock::now();
    if (bench) console.turnView(static_cast<float>(std::numbers::pi / 180.0), 0.0f);
    (*window)->beginFrame(background);
    console.frame(**window);
    (*window)->endFrame();
    const bool last =
        (o.frames > 0 && frame + 1 >= o.frames) || (bench && frame + 1 >= kBenchWarmUp + o.benchOrbitFrames);
    if (last && !o.screenshot.empty()) {
      auto image = (*window)->readFramebuffer();
      if (!image) throw std::runtime_error("gui: screenshot: " + image.error().message);
      if (auto w = writePng(o.screenshot, *image); !w) throw std::runtime_error("gui: " + w.error().message);
      std::printf("gui: wrote %s\n", o.screenshot.c_str());
    }
    (*window)->swap();
    const auto now = std::chrono::steady_clock::now();
    console.reportFrameSeconds(std::chrono::duration<double>(now - workStart).count());
    if (bench && frame >= kBenchWarmUp)
      frameSeconds.push_back(std::chrono::duration<double>(now - previousSwap).count());
    previousSwap = now;
    if (!o.stateFile.empty()) {
      // Every frame, with its number: a test waits for frames to pass between its synthetic inputs (ImGui
      // reads the mouse once per frame, and a frame may take longer than a tap on a loaded machine).
      writeState(o.stateFile, "frame " + std::to_string(frame) + "\n" + console.describeState());
    }
    if (last) break;
  }
  console.stop();
  writeState(o.stateFile, console.describeState());
  if (bench && !frameSeconds.empty()) {
    double total = 0;
    for (double t : frameSeconds) total += t;
    std::sort(frameSeconds.begin(), frameSeconds.end());
    const auto at = [&](double q) {
      return frameSeconds[static_cast<std::size_t>(q * double(frameSeconds.size() - 1))];
    };
    std::printf("bench: %zu frames at %dx%d, %s: %.1f fps, median %.2f ms, p95 %.2f ms\n", frameSeconds.size(),
                wp.width, wp.height, console.describeView().c_str(), double(frameSeconds.size()) / total, 1e3 * at(0.5),
                1e3 * at(0.95));
  }
  return std::nullopt;
}

void registerGuiCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("gui", "The operator console (window): scan, regions, with a simulated cell of its own");
  auto o = std::make_shared<GuiOptions>();
  cmd->add_option("--config", o->configPath, "cell configuration (TOML); default: the built-in simulated cell");
  cmd->add_option("--port-offset", o->portOffset, "ports of the console's own simulated cell (or of --no-sim's)");
  cmd->add_flag("--no-sim", o->noSim, "start no simulated cell: scan with the robot and camera of the configuration");
  cmd->add_option("--work", o->workDir, "folder the scans are written into")->capture_default_str();
  cmd->add_option("--cloud", o->cloudPath, "open this cloud (.ply/.pcd) at start")->check(CLI::ExistingFile);
  cmd->add_option("--landmark-model", o->modelPath, "dlib's 68-point shape predictor")->capture_default_str();
  cmd->add_option("--size", o->size, "window size WIDTHxHEIGHT (1280x800 or larger for the touchscreen)")
      ->capture_default_str();
  cmd->add_option("--screenshot", o->screenshot, "write the window to this PNG at the last frame (with --frames)");
  cmd->add_option("--frames", o->frames, "quit after this many frames (0: when the window is closed)");
  cmd->add_option("--msaa", o->msaa, "multisampling of the 3D view (0, 2, 4, 8; 4 looks smoother on a GPU)")
      ->capture_default_str()
      ->check(CLI::IsMember({0, 2, 4, 8}));
  cmd->add_option("--bench-orbit", o->benchOrbitFrames,
                  "benchmark: turn the view for N frames as fast as it draws, print the frame rate, quit")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--state-file", o->stateFile, "keep the console's state (step, task, regions) in this file");
  cmd->callback([o] {
    if (auto noWindow = runGui(*o)) {
      throw std::runtime_error("gui: " + *noWindow +
                               "; set DISPLAY, or run `skinlaser demo` for the same flow without a window");
    }
  });
}

}  // namespace skinlaser::app
