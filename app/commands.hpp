#pragma once
// Each subcommand lives in its own cmd_<name>.cpp and registers itself on the CLI here.
#include <CLI/CLI.hpp>

namespace skinlaser::app {

void registerSnapshotCommand(CLI::App& app);
void registerConfigCommand(CLI::App& app);
void registerDemoCommand(CLI::App& app);
void registerSimCommand(CLI::App& app);
void registerSegmentCommand(CLI::App& app);
void registerPlanCommand(CLI::App& app);
void registerScanCommand(CLI::App& app);
void registerReconstructCommand(CLI::App& app);
void registerGuiCommand(CLI::App& app);
void registerDryRunCommand(CLI::App& app);

}  // namespace skinlaser::app
