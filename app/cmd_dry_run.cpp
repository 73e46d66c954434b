// `skinlaser dry-run`: the robot visits every reachable shot of a plan.json in order, with the laser never
// armed (app/worker/dry_run_task.hpp), on the cell the configuration names (`skinlaser sim` for the
// simulated one). Ctrl-C stops the robot and ends the control program.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "cell_config_option.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/plan_json.hpp"
#include "worker/dry_run_task.hpp"

namespace skinlaser::app {
namespace {

struct DryRunOptions {
  std::string planPath;
  std::string configPath;
  int portOffset = -1;
  double speedFactor = 1.0;
};

void runDryRunCommand(const DryRunOptions& o) {
  auto file = readPlanJson(o.planPath);
  if (!file) throw std::runtime_error("dry-run: " + file.error().message);
  DryRunParams params = dryRunParams(cellConfigOption(o.configPath, o.portOffset));
  // Between shots the tool moves no faster than the laser's own pace (one spot per pulse).
  params.motion.toolSpeed = o.speedFactor * file->info.spotDiameter * file->info.repetitionRate;
  std::printf("dry run of %s: tool speed %.1f mm/s, the laser stays disarmed\n", o.planPath.c_str(),
              1e3 * params.motion.toolSpeed);
  DryRunProgress progress;
  const std::atomic<bool>& cancel = cancelOnInterrupt();
  auto line = [](const std::string& text) {
    std::printf("%s\n", text.c_str());
    std::fflush(stdout);
  };
  auto summary = runDryRun(file->plan, params, line, progress, cancel);
  if (!summary) throw std::runtime_error(summary.error().message);
  std::printf("visited %zu shots (%zu unreachable skipped), flange within %.2f mm of the plan, %.1f s\n",
              summary->visited, summary->skippedUnreachable, 1e3 * summary->maxPositionError, summary->seconds);
}

}  // namespace

void registerDryRunCommand(CLI::App& app) {
  auto o = std::make_shared<DryRunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "dry-run", "Move the robot through a plan's shots in order with the laser disarmed (no pulse is ever requested)");
  cmd->add_option("--plan", o->planPath, "plan.json written by `skinlaser plan` or `skinlaser demo`")->required();
  cmd->add_option("--config", o->configPath, "Cell configuration (TOML); default: the built-in simulated cell");
  cmd->add_option("--port-offset", o->portOffset, "Ports of a simulated cell started with the same offset")
      ->check(CLI::Range(0, 30000));
  cmd->add_option("--speed-factor", o->speedFactor, "Fraction of the laser's pace (spot x rate) to move at")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  cmd->callback([o] { runDryRunCommand(*o); });
}

}  // namespace skinlaser::app
