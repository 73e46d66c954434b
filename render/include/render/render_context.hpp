#pragma once
// The render interface's context: an OpenGL 3.3 core context made current on the calling thread.
// Backends (one .cpp each in render/src/): EGL headless (Mesa surfaceless / EGL device / default
// display) now; a GLFW window backend later. Nothing here includes GL or EGL headers.
#include <memory>
#include <string>

#include "pipeline/error.hpp"

namespace skinlaser::render {

class RenderContext {
 public:
  virtual ~RenderContext() = default;
  RenderContext() = default;
  RenderContext(const RenderContext&) = delete;
  RenderContext& operator=(const RenderContext&) = delete;

  /// Makes the context current on the calling thread (a context is current on one thread at a time).
  virtual Expected<void> makeCurrent() = 0;
  /// Backend and driver, e.g. "EGL surfaceless: Mesa llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5".
  virtual std::string description() const = 0;
};

/// Creates a headless OpenGL 3.3 core context through EGL and makes it current. Display, tried in
/// order: EGL_MESA_platform_surfaceless, EGL_EXT_platform_device (first device, or the index in the
/// environment variable LASER_EGL_DEVICE), the default display. Rendering goes to an OffscreenTarget.
/// With a software renderer (llvmpipe) on glibc, the first context also tells the allocator to keep
/// freed heap memory mapped (process-wide): the renderer reallocates its per-frame memory every frame.
Expected<std::unique_ptr<RenderContext>> createHeadlessContext();

}  // namespace skinlaser::render
