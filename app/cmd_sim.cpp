// `skinlaser sim`: runs the simulated treatment cell until SIGINT/SIGTERM.
#include <signal.h>

#include <cstdio>
#include <stdexcept>

#include "commands.hpp"
#include "pipeline/cell_config.hpp"
#include "sim/sim_cell.hpp"

namespace skinlaser::app {

namespace {

struct SimOptions {
  std::string configPath;
  int portOffset = 0;
  std::string head = "builtin";
  std::string headTexture;
  bool headFlipV = false;
  double headScale = 1.0;
  std::vector<double> headOffset;
  bool cb3 = false;
  bool poweredOn = false;
  bool drift = false;
  std::string truthDir;
};

void runSim(const SimOptions& o) {
  sim::SimCellParams params;
  if (!o.configPath.empty()) {
    auto cfg = loadCellConfig(o.configPath);
    if (!cfg) throw std::runtime_error(cfg.error().message);
    params.config = *cfg;
  }
  params.portOffset = o.portOffset != 0 ? o.portOffset : params.config.sim.portOffset;
  params.headMesh = o.head != "builtin" ? o.head : params.config.sim.headMesh;
  params.headLoad.texturePath = o.headTexture;
  params.headLoad.flipV = o.headFlipV;
  params.headScale = o.headScale;
  if (o.headOffset.size() == 3) params.headOffset = {o.headOffset[0], o.headOffset[1], o.headOffset[2]};
  params.cb3 = o.cb3;
  params.robotPoweredOn = o.poweredOn;
  if (o.drift) params.headDrift = sim::HeadDrift{};
  params.truthDir = o.truthDir;

  // Signals are taken synchronously by this thread only: block them before any thread starts.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  auto cell = sim::SimCell::start(params);
  if (!cell) throw std::runtime_error("cannot start the simulated cell: " + cell.error().message);
  std::printf("controller real-time threads: %s\n%s\n", (*cell)->scheduling().c_str(), (*cell)->readyLine().c_str());
  std::fflush(stdout);
  int sig = 0;
  sigwait(&set, &sig);
  std::fprintf(stderr, "sim: %s received, stopping\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  (*cell)->stop();
}

}  // namespace

void registerSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Run the simulated treatment cell (UR controller, camera, laser, TOF, head)");
  auto o = std::make_shared<SimOptions>();
  cmd->add_option("--config", o->configPath, "cell configuration (TOML); default: the built-in simulated cell");
  cmd->add_option("--port-offset", o->portOffset, "add N to every port (to run several cells)")
      ->check(CLI::Range(0, 30000));
  cmd->add_option("--head", o->head, "head mesh: builtin or a file (glTF/GLB, OBJ, PLY)");
  cmd->add_option("--head-texture", o->headTexture, "texture image for the head mesh");
  cmd->add_flag("--head-flip-v", o->headFlipV, "flip the head mesh's texture coordinates vertically");
  cmd->add_option("--head-scale", o->headScale, "scale of the head mesh to metres");
  cmd->add_option("--head-offset", o->headOffset, "x y z (m) added after scaling, to put the origin between the eyes")
      ->expected(3);
  cmd->add_flag("--cb3", o->cb3, "emulate a CB3 controller (125 Hz) instead of an e-Series (500 Hz)");
  cmd->add_flag("--powered-on", o->poweredOn, "start with the robot powered on and brakes released");
  cmd->add_flag("--drift", o->drift, "the head drifts slowly (1 mm/s, 0.5 deg/s, bounded)");
  cmd->add_option("--truth", o->truthDir, "write ground truth (head pose, pulse log) into this folder");
  cmd->callback([o] { runSim(*o); });
}

}  // namespace skinlaser::app
