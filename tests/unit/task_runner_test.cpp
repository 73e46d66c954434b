// The worker layer's task runner (one task at a time on its own thread, progress, cancel, errors) and the
// console's region colouring.
#include "worker/task_runner.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <stdexcept>
#include <thread>

#include "gui/clean_tool.hpp"
#include "gui/plan_step.hpp"
#include "gui/region_colours.hpp"

using namespace skinlaser;
using namespace skinlaser::app;
using namespace std::chrono_literals;

TEST(TaskRunner, RunsOneTaskWithProgressAndReportsItsEnd) {
  TaskRunner runner;
  EXPECT_EQ(runner.status().generation, 0u);
  std::atomic<bool> release{false};
  ASSERT_TRUE(runner.start("count", [&](const TaskRunner::Progress& progress, const std::atomic<bool>&) {
    for (int i = 0; i < 3; ++i) progress("step " + std::to_string(i));
    while (!release.load()) std::this_thread::sleep_for(1ms);
    return Expected<void>{};
  }));
  EXPECT_FALSE(runner.start("second", [](const auto&, const auto&) { return Expected<void>{}; }))
      << "a second task while one runs";
  EXPECT_TRUE(runner.status().running);
  release = true;
  runner.wait();
  const TaskRunner::Status s = runner.status();
  EXPECT_FALSE(s.running);
  EXPECT_TRUE(s.finished);
  EXPECT_FALSE(s.failed);
  EXPECT_EQ(s.name, "count");
  ASSERT_EQ(s.lines.size(), 3u);
  EXPECT_EQ(s.lines[2], "step 2");
  EXPECT_EQ(s.generation, 1u);
}

TEST(TaskRunner, CancelReachesTheTaskAndErrorsAndExceptionsBecomeItsError) {
  TaskRunner runner;
  ASSERT_TRUE(runner.start("wait", [](const TaskRunner::Progress&, const std::atomic<bool>& cancel) -> Expected<void> {
    while (!cancel.load()) std::this_thread::sleep_for(1ms);
    return makeError(ErrorCode::Cancelled, "cancelled by the operator");
  }));
  runner.cancel();
  runner.wait();
  EXPECT_TRUE(runner.status().failed);
  EXPECT_EQ(runner.status().error, "cancelled by the operator");

  // The next task starts with the flag cleared; an exception does not leave its thread.
  ASSERT_TRUE(runner.start("throw", [](const TaskRunner::Progress&, const std::atomic<bool>& cancel) -> Expected<void> {
    if (cancel.load()) return makeError(ErrorCode::Cancelled, "stale cancel");
    throw std::runtime_error("disk full");
  }));
  runner.wait();
  EXPECT_TRUE(runner.status().failed);
  EXPECT_NE(runner.status().error.find("disk full"), std::string::npos) << runner.status().error;
  EXPECT_EQ(runner.status().generation, 2u);
}

TEST(TaskRunner, DestructionCancelsARunningTask) {
  std::atomic<bool> ended{false};
  {
    TaskRunner runner;
    ASSERT_TRUE(runner.start("forever", [&](const TaskRunner::Progress&, const std::atomic<bool>& cancel) {
      while (!cancel.load()) std::this_thread::sleep_for(1ms);
      ended = true;
      return Expected<void>{};
    }));
  }
  EXPECT_TRUE(ended.load());
}

TEST(RegionColours, SelectedRegionsTakeTheirColourOthersKeepTheSkinsWithATint) {
  Cloud cloud;
  for (int i = 0; i < 3; ++i)
    cloud.points.push_back({Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), {200, 100, 50}});
  cloud.hasColors = true;
  const std::vector<FaceRegion> labels = {FaceRegion::Nose, FaceRegion::Forehead, FaceRegion::None};
  std::array<bool, 8> selected{};
  selected[static_cast<std::size_t>(FaceRegion::Nose)] = true;
  colourByRegion(cloud, labels, selected);
  EXPECT_EQ(cloud.points[0].c, regionColour(FaceRegion::Nose));
  const Rgb forehead = regionColour(FaceRegion::Forehead);
  for (std::size_t j = 0; j < 3; ++j) {
    const Rgb skin{200, 100, 50};
    EXPECT_NEAR(cloud.points[1].c[j], 0.2 * forehead[j] + 0.8 * skin[j], 1.0);
  }
  EXPECT_EQ(cloud.points[2].c, (Rgb{110, 55, 27}));
  EXPECT_NE(regionColour(FaceRegion::LeftCheek), regionColour(FaceRegion::RightCheek));
}

TEST(CleanTool, LassoDeletesOrKeepsThroughTheShownPointsAndUndoes) {
  // Scan of 6 points, 4 shown (1 and 4 already deleted); the lasso selected shown points 0 and 2.
  const std::vector<std::uint8_t> kept = {1, 0, 1, 1, 0, 1};
  const std::vector<std::size_t> shown = {0, 2, 3, 5};
  const std::vector<std::uint8_t> selected = {1, 0, 1, 0};
  EXPECT_EQ(applySelection(kept, shown, selected, true), (std::vector<std::uint8_t>{0, 0, 1, 0, 0, 1}));
  EXPECT_EQ(applySelection(kept, shown, selected, false), (std::vector<std::uint8_t>{1, 0, 0, 1, 0, 0}));
  // A selection that does not match the shown points changes nothing.
  EXPECT_EQ(applySelection(kept, shown, std::vector<std::uint8_t>{1}, true), kept);
  CleanTool tool;
  tool.reset(6);
  EXPECT_EQ(tool.keptCount(), 6u);
  EXPECT_EQ(tool.edits(), 0u);
  EXPECT_EQ(tool.historySize(), 1u);
}

TEST(PlanSettings, FluenceIsDerivedAndAnAbsurdSetIsRefusedWithTheReason) {
  const LaserLimits limits;    // at most 12 J/cm2
  app::PlanSettings settings;  // 4 mm, 600 mJ, 10 Hz: 4.77 J/cm2
  auto ok = app::laserParamsOf(settings, limits);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_NEAR(ok->fluenceJPerCm2(), 0.6 / (3.14159265358979 * 0.2 * 0.2), 1e-9);
  settings.spotDiameter = 0.0025;  // 12.2 J/cm2
  auto tooHot = app::laserParamsOf(settings, limits);
  ASSERT_FALSE(tooHot);
  EXPECT_NE(tooHot.error().message.find("fluence"), std::string::npos) << tooHot.error().message;
  settings.spotDiameter = 0.004;
  settings.repetitionRate = 0;
  EXPECT_FALSE(app::laserParamsOf(settings, limits));
  settings.repetitionRate = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(app::laserParamsOf(settings, limits));
}

TEST(PlanPreview, ShotsArePlannedVisitedOrUnreachableInTheirOwnColours) {
  ShotPlan plan;
  for (int r = 0; r < 2; ++r) {
    RegionPlan region;
    region.region = r == 0 ? FaceRegion::Nose : FaceRegion::UpperLip;
    for (int k = 0; k < 3; ++k) {
      PlannedShot shot;
      shot.position = Eigen::Vector3d(0.004 * k, 0.01 * r, 0);
      shot.normal = Eigen::Vector3d::UnitZ();
      if (!(r == 1 && k == 0)) shot.joints = Joints{};  // the second region's first shot is unreachable
      region.shots.push_back(shot);
    }
    plan.regions.push_back(region);
  }
  EXPECT_EQ(app::shotCount(plan, false), 6u);
  EXPECT_EQ(app::shotCount(plan, true), 5u);
  // Four reachable shots visited: the first region's three and the second region's second.
  const TriangleMesh mesh = app::planPreviewMesh(plan, 0.004, 4, std::nullopt);
  ASSERT_TRUE(mesh.hasColors());
  std::vector<Rgb> centres;
  // Disks come region by region, 17 vertices each (centre first), then the region's ribbon (4 per segment).
  std::size_t v = 0;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 3; ++k, v += 17) centres.push_back(mesh.colors[v]);
    v += 2 * 4;
  }
  ASSERT_EQ(v, mesh.vertices.size());
  const Rgb planned = {120, 230, 255}, visited = {255, 150, 40}, unreachable = {255, 40, 40};
  EXPECT_EQ(centres[0], visited);
  EXPECT_EQ(centres[2], visited);
  EXPECT_EQ(centres[3], unreachable);
  EXPECT_EQ(centres[4], visited);
  EXPECT_EQ(centres[5], planned);
  // The tool at shot 4 (plan order) adds its cone: 2 + 24 vertices.
  const TriangleMesh withTool = app::planPreviewMesh(plan, 0.004, 0, 4);
  EXPECT_EQ(withTool.vertices.size(), mesh.vertices.size() + 26u);
}
