#pragma once
// The operator console: the steps the operator follows at the chair, each a panel on the left (Scan,
// Clean, Regions with a custom region drawn on the face, Plan, Treat), the face in the 3D view on the
// right, START and STOP always on screen, and a status bar.
// Everything long (the scan with the robot and camera, the reconstruction, the segmentation) runs as a
// task of the worker layer; a frame only reads its status and picks up its result once it has finished.
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "gui/clean_tool.hpp"
#include "gui/cloud_view.hpp"
#include "gui/custom_region.hpp"
#include "gui/plan_step.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/safety_zone.hpp"
#include "render/window.hpp"
#include "worker/cell_monitor.hpp"
#include "worker/dry_run_task.hpp"
#include "worker/task_runner.hpp"

namespace skinlaser::app {

struct ConsoleParams {
  CellConfig config;                               ///< the cell the scan drives (the simulated one by default)
  std::filesystem::path workDir;                   ///< each scan writes a new folder under it
  std::string landmarkModel;                       ///< dlib's 68-point shape predictor
  std::string cellDescription;                     ///< shown in the status bar, e.g. "simulated cell (built-in head)"
  std::optional<std::filesystem::path> openCloud;  ///< a cloud to show at start (no scan, no regions)
  /// The simulated cell's TOF pseudo-terminals, when the console started that cell (for the sensors whose
  /// device is "sim"); the status bar reads the sensors through them.
  std::array<std::string, 3> simulatedTofDevices;
};

/// What the scan task leaves for the UI (written on the worker thread, read after it finished).
struct ScanOutcome {
  std::filesystem::path dir;
  Cloud cloud;
  Pose T_B_C = Pose::Identity();  ///< the frontal camera
  std::optional<SegmentationResult> regions;
  std::string summary;
};

/// What the plan task leaves for the UI.
struct PlanOutcome {
  ShotPlan plan;
  LaserParams laser;
  ShotPattern pattern = ShotPattern::Hex;
  double seconds = 0;
};

enum class ConsoleStep { Scan, Clean, Regions, Plan, Treat };

class Console {
 public:
  explicit Console(ConsoleParams params);
  /// One frame: input, panels, the 3D view (between window.beginFrame() and endFrame()).
  void frame(render::Window& window);
  /// The operator's STOP: cancels whatever runs (the scan stops the robot).
  void stop();
  /// Turns the 3D view (radians), as the on-screen buttons do (the frame-rate benchmark).
  void turnView(float yaw, float pitch) { m_view.orbitBy(yaw, pitch); }
  /// The last frame's compute and draw time (without the wait for input), for the 3D view's level of detail.
  void reportFrameSeconds(double seconds) { m_view.reportFrameSeconds(seconds); }
  /// What the 3D view shows, e.g. "300127 points".
  std::string describeView() const;
  /// One line per fact the console shows (for the log and the GUI test): step, task, cloud, regions, and
  /// where each control is on screen ("control start_scan X Y W H").
  std::string describeState() const;

 private:
  void drawSidebar(float width, float height);
  void drawScanPanel();
  void drawRegionsPanel();
  /// One region's select / deselect button.
  void drawRegionButton(FaceRegion region, float width);
  void drawCustomRegionControls(float width);
  /// The regions to plan: selected and with kept points, the seven then the custom one.
  std::vector<FaceRegion> regionsToPlan() const;
  void drawPlanPanel();
  void drawTreatPanel();
  void drawTaskLog(const TaskRunner::Status& status, const char* what);
  void startPlan();
  void startDryRun();
  /// Drops the plan when the points or the regions it was made for changed.
  void checkPlanStillValid();
  void updateOverlay();
  void openScan(ScanOutcome scan);
  void drawStatusBar(float top, float width, float height);
  void drawViewButtons(float left, float top, float width);
  /// START and STOP, always on screen, at the bottom right of the 3D view.
  void drawStartStop(float left, float top, float width, float height);
  void drawPlanFigures(float left, float top);
  void startScan();
  void pickUpResults(render::Window& window);
  void showCloud(bool refit);
  /// Remembers where the last item drawn is on screen, under `name` (for describeState()).
  void recordControl(const std::string& name);

  ConsoleParams m_params;
  TaskRunner m_runner;
  TaskRunner::Status m_status;             ///< the runner's status, read at the start of each frame
  std::unique_ptr<CellMonitor> m_monitor;  ///< what the devices report (robot, laser, TOF)
  CellReport m_cell;                       ///< its report, read at the start of each frame
  std::string m_touchInput;                ///< the window's touch source (for the state export)
  std::shared_ptr<ScanOutcome> m_pending;  ///< written by the task; taken by the UI
  std::shared_ptr<PlanOutcome> m_pendingPlan;
  std::shared_ptr<DryRunProgress> m_dryRun;  ///< shots the dry run reached (read while it runs)
  std::optional<ScanOutcome> m_scan;         ///< the scan the console shows
  std::uint64_t m_pickedGeneration = 0;
  CloudView m_view;
  CleanTool m_clean;
  Cloud m_shown;                                              ///< the scan's kept points, as drawn
  std::vector<std::size_t> m_shownToScan;                     ///< their indices in the scan
  std::vector<FaceRegion> m_shownLabels;                      ///< their regions (when the scan has regions)
  std::array<std::size_t, kRegionLabelCount> m_keptCounts{};  ///< kept points per region (the custom one too)
  ConsoleStep m_step = ConsoleStep::Scan;
  bool m_colourByRegion = true;
  std::array<bool, kRegionLabelCount> m_selected{};  ///< by FaceRegion value
  CustomRegionTool m_custom;
  bool m_viewDirty = false;
  PlanStep m_planStep;
  std::vector<std::uint8_t> m_plannedKept;  ///< the clean mask and regions the plan was made for
  std::array<bool, kRegionLabelCount> m_plannedSelected{};
  std::vector<std::uint8_t> m_plannedCustom;
  bool m_overlayDirty = false;
  std::size_t m_overlayVisited = 0;
  std::optional<std::size_t> m_overlayTool;
  /// The Clean tool's pending-deletion version the view highlights (or none / not yet known).
  static constexpr std::size_t kNoHighlight = std::size_t(-2), kHighlightUnknown = std::size_t(-1);
  std::size_t m_highlightShown = kHighlightUnknown;
  /// Where the tool is drawn (a shot, counted over the plan): its TOF rays cast on the shown points and
  /// the zone their readings give, as the sensors would see it there.
  struct ToolZone {
    std::size_t shot = 0;
    std::array<TofRay, 3> rays;
    SafetyZone zone = SafetyZone::Danger;
  };
  std::optional<ToolZone> m_toolZone;
  std::string m_message;  ///< the last error or notice for the status bar
  bool m_messageIsError = false;
  std::map<std::string, std::array<int, 4>> m_controls;  ///< name -> x, y, width, height (px)
};

}  // namespace skinlaser::app
