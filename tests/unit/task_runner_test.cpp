// The worker layer's task runner (one task at a time on its own thread, progress, cancel, errors) and the
// console's pure step logic (clean tool, plan settings).
#include "worker/task_runner.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <stdexcept>
#include <thread>

#include "gui/clean_tool.hpp"
#include "gui/custom_region.hpp"
#include "gui/plan_step.hpp"
#include "render/region_colours.hpp"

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
  EXPECT_TRUE(runner.status().cancelled);  // shown as stopped, not as an error

  // The next task starts with the flag cleared; an exception does not leave its thread.
  ASSERT_TRUE(runner.start("throw", [](const TaskRunner::Progress&, const std::atomic<bool>& cancel) -> Expected<void> {
    if (cancel.load()) return makeError(ErrorCode::Cancelled, "stale cancel");
    throw std::runtime_error("disk full");
  }));
  runner.wait();
  EXPECT_TRUE(runner.status().failed);
  EXPECT_NE(runner.status().error.find("disk full"), std::string::npos) << runner.status().error;
  EXPECT_FALSE(runner.status().cancelled);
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

TEST(CustomRegion, ItsPointsLeaveTheirFaceRegionAndTheRestKeepTheirs) {
  const std::vector<FaceRegion> labels = {FaceRegion::Nose, FaceRegion::None, FaceRegion::LeftCheek,
                                          FaceRegion::Forehead};
  const std::vector<std::uint8_t> custom = {1, 1, 0, 0};
  EXPECT_EQ(
      app::withCustomRegion(labels, custom),
      (std::vector<FaceRegion>{FaceRegion::Custom, FaceRegion::Custom, FaceRegion::LeftCheek, FaceRegion::Forehead}));
  EXPECT_EQ(app::withCustomRegion(labels, {}), labels);  // no custom region
  app::CustomRegionTool tool;
  tool.reset(4);
  EXPECT_EQ(tool.count(), 0u);
  EXPECT_FALSE(tool.armed());
  tool.arm(true);
  EXPECT_TRUE(tool.armed());
  for (FaceRegion r : kFaceRegions) EXPECT_NE(render::regionColour(FaceRegion::Custom), render::regionColour(r));
  EXPECT_NE(render::regionColour(FaceRegion::Custom), render::regionColour(FaceRegion::None));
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
