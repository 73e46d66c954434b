// `skinlaser gui` in a real window under Xvfb, with the simulated cell the console starts itself, driven by
// synthetic clicks (xdotool) as an operator's taps: start the scan, watch it run, lasso-delete the top of
// the head and undo it, see the seven regions and keep two, draw a custom region on a cheek, have a
// too-small spot refused, plan, preview with the tool animated, START the dry run, STOP it, close. Checked
// through the console's state file (its step, task, regions, settings, plan and where each control is on
// screen); screenshots of every step go to test-output/gui/.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "background_cli.hpp"
#include "pipeline/image.hpp"
#include "port_offsets.hpp"

using namespace skinlaser;
using namespace std::chrono_literals;

namespace {

const std::string kOut = std::string(LASER_TEST_OUT) + "/gui";

/// An X server of its own for the test (Xvfb, 1280x800x24), on the first free display from :140.
class VirtualDisplay {
 public:
  VirtualDisplay() {
    for (int n = 140 + ::getpid() % 40; n < 240; ++n) {
      if (std::filesystem::exists("/tmp/.X" + std::to_string(n) + "-lock")) continue;
      m_display = ":" + std::to_string(n);
      m_pid = ::fork();
      if (m_pid == 0) {
        const int devnull = ::open("/dev/null", O_WRONLY);
        ::dup2(devnull, 1);
        ::dup2(devnull, 2);
        ::execlp("Xvfb", "Xvfb", m_display.c_str(), "-screen", "0", "1280x800x24", "-nolisten", "tcp",
                 static_cast<char*>(nullptr));
        ::_exit(127);
      }
      const std::string socket = "/tmp/.X11-unix/X" + std::to_string(n);
      for (int i = 0; i < 100 && !std::filesystem::exists(socket); ++i) std::this_thread::sleep_for(100ms);
      m_ready = std::filesystem::exists(socket);
      return;
    }
  }
  ~VirtualDisplay() {
    if (m_pid > 0) {
      ::kill(m_pid, SIGTERM);
      ::waitpid(m_pid, nullptr, 0);
    }
  }
  bool ready() const { return m_ready; }
  const std::string& name() const { return m_display; }

 private:
  std::string m_display;
  pid_t m_pid = -1;
  bool m_ready = false;
};

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

/// The console's state: its lines by their first word (a control's line by "control NAME").
std::map<std::string, std::string> parseState(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string key, rest;
    words >> key;
    if (key == "control") {
      std::string name;
      words >> name;
      key += " " + name;
    }
    std::getline(words >> std::ws, rest);
    out[key] = rest;
  }
  return out;
}

bool waitForState(const std::string& path, const std::string& key, const std::string& value,
                  std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    const auto state = parseState(readFile(path));
    if (auto it = state.find(key); it != state.end() && it->second.find(value) != std::string::npos) return true;
    std::this_thread::sleep_for(200ms);
  }
  return false;
}

int run(const std::string& command) {
  return std::system(command.c_str());
}

/// Waits until the console has drawn `frames` more frames (its state file carries the frame number).
bool waitFrames(const std::string& statePath, long frames) {
  auto frameNow = [&] {
    long n = -1;
    std::istringstream(parseState(readFile(statePath))["frame"]) >> n;
    return n;
  };
  const long start = frameNow();
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end) {
    if (start >= 0 && frameNow() >= start + frames) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

/// Synthetic input one step at a time ("mousemove X Y", "mousedown 1", ...), each followed by two of the
/// console's frames: ImGui reads the mouse once per frame, so no step falls between two reads unseen
/// however slowly the machine draws.
bool input(const std::string& statePath, const std::vector<std::string>& steps) {
  for (const std::string& step : steps) {
    if (run("xdotool " + step) != 0 || !waitFrames(statePath, 2)) return false;
  }
  return true;
}

/// Taps the middle of a control the console reported.
bool tap(const std::string& statePath, const std::string& control) {
  const auto state = parseState(readFile(statePath));
  const auto it = state.find("control " + control);
  if (it == state.end()) return false;
  int x = 0, y = 0, w = 0, h = 0;
  std::istringstream(it->second) >> x >> y >> w >> h;
  return input(statePath, {"mousemove " + std::to_string(x + w / 2) + " " + std::to_string(y + h / 2), "mousedown 1",
                           "mouseup 1"});
}

void screenshot(const std::string& name) {
  EXPECT_EQ(run("import -window root " + kOut + "/" + name + ".png"), 0) << name;
}

}  // namespace

TEST(GuiConsole, ScanCleanPlanDryRunAndStopUnderXvfb) {
  VirtualDisplay display;
  ASSERT_TRUE(display.ready()) << "Xvfb did not start";
  ::setenv("DISPLAY", display.name().c_str(), 1);
  std::filesystem::remove_all(kOut);
  std::filesystem::create_directories(kOut);
  const std::string state = kOut + "/state.txt", work = kOut + "/work";
  // The console's own cell on ports derived from this process's id, and on others where one of those is
  // taken (port_offsets.hpp), between SimProcess's offsets.
  std::unique_ptr<test::BackgroundCli> started;
  bool window = false;
  for (int attempt = 0; attempt < 6 && !window; ++attempt) {
    const int offset = test::PortOffsets{2050, 250, 100, 11}.at(attempt);
    started.reset();
    std::filesystem::remove(state);
    started = std::make_unique<test::BackgroundCli>(
        std::vector<std::string>{"gui", "--port-offset", std::to_string(offset), "--work", work, "--state-file", state},
        kOut + "/gui.log");
    window = started->waitForOutput("gui: GLFW window", 60s);
    if (!window && started->output().find("Address already in use") == std::string::npos) break;
  }
  test::BackgroundCli& gui = *started;
  ASSERT_TRUE(window) << gui.output();
  ASSERT_TRUE(waitForState(state, "step", "scan", 30s)) << readFile(state);
  // The status bar reads the devices of the cell: the robot over RTDE, the laser's control port, the TOF lines.
  EXPECT_TRUE(waitForState(state, "cell_robot", "connected fresh mode POWER_OFF safety NORMAL", 30s))
      << readFile(state);
  EXPECT_TRUE(waitForState(state, "cell_laser", "STANDBY fault none", 30s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "cell_zone", "free", 30s)) << readFile(state);
  // Touch comes from XInput 2.2 raw events; Xvfb has the extension but no touchscreen.
  EXPECT_TRUE(waitForState(state, "touch_input", "XInput 2.2: no touchscreen", 10s)) << readFile(state);
  screenshot("01_start");

  // Scan: the task runs on the worker thread while the window keeps drawing.
  ASSERT_TRUE(tap(state, "start_scan")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "task", "scan running", 20s)) << readFile(state) << gui.output();
  std::this_thread::sleep_for(3s);
  screenshot("02_scanning");
  ASSERT_TRUE(waitForState(state, "task", "scan done", 900s)) << readFile(state) << gui.output();
  ASSERT_TRUE(waitForState(state, "step", "clean", 10s)) << readFile(state);
  auto s = parseState(readFile(state));
  auto shownPoints = [&] {
    const std::string c = parseState(readFile(state))["cloud"];  // "points N of M"
    std::istringstream in(c);
    std::string word;
    long shown = -1, total = -1;
    in >> word >> shown >> word >> total;
    return std::pair{shown, total};
  };
  const auto [before, total] = shownPoints();
  EXPECT_EQ(before, total);

  // Clean: a free-hand lasso over the top of the head deletes the points inside it, through all depths.
  int vx = 0, vy = 0, vw = 0, vh = 0;
  std::istringstream(s["control view"]) >> vx >> vy >> vw >> vh;
  ASSERT_GT(vw, 400) << s["control view"];
  auto at = [&](double fx, double fy) {
    return std::to_string(vx + int(fx * vw)) + " " + std::to_string(vy + int(fy * vh));
  };
  ASSERT_TRUE(input(state, {"mousemove " + at(0.25, 0.12), "mousedown 1", "mousemove " + at(0.55, 0.12),
                            "mousemove " + at(0.55, 0.33), "mousemove " + at(0.25, 0.33), "mousemove " + at(0.25, 0.14),
                            "mouseup 1"}));
  ASSERT_TRUE(waitForState(state, "clean", "edits 1", 30s)) << readFile(state);
  const auto [afterLasso, total2] = shownPoints();
  EXPECT_EQ(total2, total);
  EXPECT_LT(afterLasso, total - 1000) << "the lasso deleted too few points";
  EXPECT_GT(afterLasso, total / 2) << "the lasso deleted too many points";
  screenshot("03_lasso_deleted");
  // Undo brings every point back.
  ASSERT_TRUE(tap(state, "clean_undo")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "clean", "edits 0", 30s)) << readFile(state);
  EXPECT_EQ(shownPoints().first, total);
  screenshot("04_lasso_undone");
  // A polygon of three taps over the chin highlights what Apply would delete; going back to free hand drops it.
  ASSERT_TRUE(tap(state, "clean_polygon")) << readFile(state);
  ASSERT_TRUE(input(state, {"mousemove " + at(0.38, 0.55), "mousedown 1", "mouseup 1", "mousemove " + at(0.62, 0.55),
                            "mousedown 1", "mouseup 1", "mousemove " + at(0.50, 0.72), "mousedown 1", "mouseup 1"}));
  ASSERT_TRUE(waitFrames(state, 3));
  long pending = 0;
  std::string pendingWord;
  std::istringstream(parseState(readFile(state))["polygon"]) >> pendingWord >> pending;  // "pending N"
  EXPECT_GT(pending, 200) << readFile(state);
  EXPECT_LT(pending, total / 3) << readFile(state);
  EXPECT_EQ(shownPoints().first, total) << "a pending polygon deletes nothing";
  screenshot("04b_polygon_pending");
  // Apply deletes exactly what it showed; undo brings it back. Then back to free hand.
  ASSERT_TRUE(tap(state, "clean_apply_polygon")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "clean", "edits 1", 30s)) << readFile(state);
  EXPECT_EQ(shownPoints().first, total - pending) << readFile(state);
  EXPECT_TRUE(waitForState(state, "polygon", "pending 0", 10s)) << "the corners are used up" << readFile(state);
  ASSERT_TRUE(tap(state, "clean_undo")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "clean", "edits 0", 30s)) << readFile(state);
  EXPECT_EQ(shownPoints().first, total);
  ASSERT_TRUE(tap(state, "clean_freehand")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "polygon", "pending 0", 10s)) << readFile(state);

  // Regions.
  ASSERT_TRUE(tap(state, "step_regions")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "step", "regions", 20s)) << readFile(state);
  screenshot("05_regions");
  s = parseState(readFile(state));
  EXPECT_GT(total, 10000) << s["cloud"];
  // Seven regions, each with points, all selected.
  std::istringstream regions(s["regions"]);
  int count = 0;
  for (std::string item; regions >> item; ++count) {
    EXPECT_GT(std::stoi(item.substr(item.find('=') + 1)), 100) << item;
  }
  EXPECT_EQ(count, 7) << s["regions"];
  EXPECT_NE(s["selected"].find("left_cheek"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(s["scan"] + "/cloud.ply")) << s["scan"];

  // Taps deselect five regions: the nose and the upper lip stay selected.
  for (const char* region : {"left_cheek", "left_jaw", "right_cheek", "right_jaw", "forehead"}) {
    ASSERT_TRUE(tap(state, std::string("region_") + region)) << readFile(state);
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (std::chrono::steady_clock::now() < deadline &&
           parseState(readFile(state))["selected"].find(region) != std::string::npos) {
      std::this_thread::sleep_for(200ms);
    }
  }
  s = parseState(readFile(state));
  EXPECT_EQ(s["selected"], "nose upper_lip") << s["selected"];
  screenshot("06_two_regions_selected");

  // A custom region: a loop drawn on the cheek on the screen's left (the patient's right cheek) takes the
  // skin seen inside it, and is selected with the two.
  ASSERT_TRUE(tap(state, "custom_draw")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "custom", "drawing 1", 10s)) << readFile(state);
  ASSERT_TRUE(input(state, {"mousemove " + at(0.37, 0.45), "mousedown 1", "mousemove " + at(0.44, 0.45),
                            "mousemove " + at(0.44, 0.53), "mousemove " + at(0.37, 0.53), "mousemove " + at(0.37, 0.46),
                            "mouseup 1"}));
  ASSERT_TRUE(waitForState(state, "custom", "drawing 0", 30s)) << readFile(state);
  s = parseState(readFile(state));
  {
    std::istringstream custom(s["custom"]);  // "points N drawing 0"
    std::string word;
    long points = 0;
    custom >> word >> points;
    EXPECT_GT(points, 100) << s["custom"];
    EXPECT_LT(points, 1700) << s["custom"] << ": more than the loop around part of one cheek";
  }
  EXPECT_EQ(s["selected"], "nose upper_lip custom") << s["selected"];
  screenshot("06b_custom_region");

  // Plan: a spot too small for 600 mJ is refused with the fluence as the reason; back at 4 mm it plans.
  ASSERT_TRUE(tap(state, "step_plan")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "step", "plan", 20s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "settings", "valid 1", 10s)) << readFile(state);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(tap(state, "spot_minus")) << readFile(state);
    std::this_thread::sleep_for(400ms);
  }
  EXPECT_TRUE(waitForState(state, "settings", "spot_mm 2.5 ", 10s)) << readFile(state);
  s = parseState(readFile(state));
  EXPECT_NE(s["settings"].find("valid 0"), std::string::npos) << s["settings"];
  EXPECT_NE(s["settings_refused"].find("fluence"), std::string::npos) << s["settings_refused"];
  screenshot("07_settings_refused");
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(tap(state, "spot_plus")) << readFile(state);
    std::this_thread::sleep_for(400ms);
  }
  ASSERT_TRUE(waitForState(state, "settings", "spot_mm 4 ", 10s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "settings", "valid 1", 10s)) << readFile(state);
  ASSERT_TRUE(tap(state, "make_plan")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "task", "plan done", 300s)) << readFile(state) << gui.output();
  ASSERT_TRUE(waitForState(state, "plan", "shots", 10s)) << readFile(state);
  s = parseState(readFile(state));
  {
    std::istringstream plan(s["plan"]);  // "shots N reachable M phi F overlap O regions nose:n upper_lip:u"
    std::string word;
    long shots = 0, reachable = 0;
    double phi = 0, overlap = 1;
    plan >> word >> shots >> word >> reachable >> word >> phi >> word >> overlap;
    EXPECT_GT(shots, 30) << s["plan"];
    EXPECT_EQ(reachable, shots) << s["plan"];
    EXPECT_GT(phi, 0.4) << s["plan"];  // nose, upper lip and the custom patch, jointly (hex, 4 mm, disks inside)
    EXPECT_LT(overlap, 1e-6) << s["plan"];
    EXPECT_NE(s["plan"].find("nose:"), std::string::npos) << s["plan"];
    EXPECT_NE(s["plan"].find("upper_lip:"), std::string::npos) << s["plan"];
    EXPECT_NE(s["plan"].find("custom:"), std::string::npos) << s["plan"];
    EXPECT_EQ(s["plan"].find("forehead"), std::string::npos) << s["plan"];
  }
  ASSERT_TRUE(tap(state, "animate_tool")) << readFile(state);
  std::this_thread::sleep_for(1500ms);
  screenshot("08_plan_preview");

  // Treat: START runs the plan on the simulated robot with the laser disarmed; STOP stops it.
  ASSERT_TRUE(tap(state, "start")) << readFile(state);
  ASSERT_TRUE(waitForState(state, "task", "dry_run running", 20s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "step", "treat", 10s)) << readFile(state);
  const auto visitedDeadline = std::chrono::steady_clock::now() + 180s;
  long visited = 0;
  std::set<std::string> laserStates, zones;
  bool robotRunning = false;
  while (std::chrono::steady_clock::now() < visitedDeadline && visited < 5) {
    auto now = parseState(readFile(state));
    std::istringstream in(now["dry_run"]);  // "visited K of N"
    std::string word;
    in >> word >> visited;
    laserStates.insert(now["cell_laser"]);
    zones.insert(now["cell_zone"].substr(0, now["cell_zone"].find(' ')));
    robotRunning =
        robotRunning || now["cell_robot"].find("mode RUNNING safety NORMAL program PLAYING") != std::string::npos;
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_GE(visited, 5) << readFile(state) << gui.output();
  // As the laser reports it: never out of STANDBY in a dry run. At the shots the sensors see the face.
  EXPECT_EQ(laserStates, std::set<std::string>{"STANDBY fault none"});
  EXPECT_TRUE(robotRunning) << "the status bar never showed the robot running its program";
  EXPECT_TRUE(zones.count("operation")) << "the TOF readings never put the tool in the operation zone at a shot";
  screenshot("09_dry_run");

  // STOP is always there and answers: the dry run ends, cancelled, and the robot stands.
  ASSERT_TRUE(tap(state, "stop"));
  EXPECT_TRUE(waitForState(state, "task", "dry_run cancelled", 60s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "error", "stopped by the operator", 10s)) << readFile(state);
  EXPECT_TRUE(waitForState(state, "message", "stopped by the operator", 10s)) << readFile(state);
  std::istringstream stopped(parseState(readFile(state))["dry_run"]);
  std::string word;
  long visitedAtStop = 0, planned = 0;
  stopped >> word >> visitedAtStop >> word >> planned;
  EXPECT_LT(visitedAtStop, planned) << "STOP came after the dry run had ended";
  std::this_thread::sleep_for(2s);
  std::istringstream later(parseState(readFile(state))["dry_run"]);
  long visitedLater = 0;
  later >> word >> visitedLater;
  EXPECT_EQ(visitedLater, visitedAtStop) << "the robot went on after STOP";
  screenshot("10_stopped");
  gui.signal(SIGTERM);
  EXPECT_EQ(gui.wait(60s), 0) << gui.output();

  // The screenshots are the window, not a blank screen: the 3D view holds the face's colours.
  auto shot = readImage(kOut + "/05_regions.png");
  ASSERT_TRUE(shot) << shot.error().message;
  EXPECT_EQ(shot->width, 1280);
  std::size_t coloured = 0;
  for (int y = 100; y < 700; ++y) {
    for (int x = 500; x < 1200; ++x) {
      const std::uint8_t* p = shot->at(x, y);
      if (std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 60) ++coloured;
    }
  }
  EXPECT_GT(coloured, 20000u) << "the regions' colours are not in the 3D view";
}
