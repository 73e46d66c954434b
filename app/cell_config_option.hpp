#pragma once
// The cell configuration a subcommand runs with: `--config FILE` (TOML, docs/config.md) or the built-in
// simulated cell, with `--port-offset N` applied when given (>= 0). A bad file throws with its reason.
#include <stdexcept>
#include <string>

#include "pipeline/cell_config.hpp"

namespace skinlaser::app {

inline CellConfig cellConfigOption(const std::string& path, int portOffset = -1) {
  CellConfig config = defaultCellConfig();
  if (!path.empty()) {
    auto loaded = loadCellConfig(path);
    if (!loaded) throw std::runtime_error(loaded.error().message);
    config = *loaded;
  }
  if (portOffset >= 0) config.sim.portOffset = portOffset;
  return config;
}

}  // namespace skinlaser::app
