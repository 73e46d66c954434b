// skinlaser: the operator console and its command-line tools.
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"SkinLaser Console: robotic facial skin photo-rejuvenation (scan, segment, plan, treat)"};
  app.set_version_flag("--version", std::string("skinlaser ") + SKINLASER_VERSION);
  app.require_subcommand(1);
  skinlaser::app::registerSnapshotCommand(app);
  skinlaser::app::registerConfigCommand(app);
  skinlaser::app::registerDemoCommand(app);
  skinlaser::app::registerSimCommand(app);
  skinlaser::app::registerSegmentCommand(app);
  skinlaser::app::registerPlanCommand(app);
  skinlaser::app::registerScanCommand(app);
  skinlaser::app::registerReconstructCommand(app);
  skinlaser::app::registerGuiCommand(app);
  skinlaser::app::registerDryRunCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skinlaser: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
