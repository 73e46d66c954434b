#include "pipeline/assets.hpp"

#include <cstdlib>
#include <filesystem>

namespace skinlaser {

std::string assetDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (const char* env = std::getenv("SKINLASER_ASSET_DIR"); env && *env) return env;
  for (const char* dir : {SKINLASER_BUILD_ASSET_DIR, SKINLASER_INSTALL_ASSET_DIR}) {
    if (fs::exists(fs::path(dir) / "builtin_head.glb", ec)) return dir;
  }
  return SKINLASER_BUILD_ASSET_DIR;
}

std::string builtinHeadPath() {
  return assetDir() + "/builtin_head.glb";
}
std::string builtinHeadLandmarksPath() {
  return assetDir() + "/builtin_head_landmarks.json";
}

}  // namespace skinlaser
