// EGL headless backend of RenderContext: an OpenGL 3.3 core context without any window system.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "gl_util.hpp"
#include "render/render_context.hpp"

namespace skinlaser::render {
namespace {

std::string eglErrorText(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
  return std::string(what) + " failed (EGL error " + code + ")";
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + n, name)) {
    const bool startOk = p == list || p[-1] == ' ';
    const bool endOk = p[n] == ' ' || p[n] == '\0';
    if (startOk && endOk) return true;
  }
  return false;
}

// EGL displays are per-process singletons for a platform and native display: eglTerminate would end
// every context on them, so displays are reference-counted across RenderContexts.
std::mutex g_displayMutex;
std::map<EGLDisplay, int> g_displayUsers;

void retainDisplay(EGLDisplay display) {
  std::lock_guard lock(g_displayMutex);
  ++g_displayUsers[display];
}

void releaseDisplay(EGLDisplay display) {
  std::lock_guard lock(g_displayMutex);
  if (--g_displayUsers[display] <= 0) {
    g_displayUsers.erase(display);
    eglTerminate(display);
  }
}

struct OpenedDisplay {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string platform;
};

// Tries surfaceless Mesa, then the EGL device platform, then the default display; returns the first
// that initialises.
Expected<OpenedDisplay> openDisplay() {
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::string tried;
  auto tryInit = [&](EGLDisplay display, const char* platform) -> bool {
    if (display == EGL_NO_DISPLAY) {
      tried += std::string(tried.empty() ? "" : "; ") + platform + ": no display";
      return false;
    }
    EGLint major = 0, minor = 0;
    if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
      tried += std::string(tried.empty() ? "" : "; ") + eglErrorText(platform);
      return false;
    }
    return true;
  };

  if (hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (tryInit(display, "EGL surfaceless")) return OpenedDisplay{display, "EGL surfaceless"};
  }
  if (hasExtension(clientExtensions, "EGL_EXT_platform_device") &&
      hasExtension(clientExtensions, "EGL_EXT_device_enumeration")) {
    auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLint count = 0;
    if (queryDevices != nullptr && queryDevices(0, nullptr, &count) == EGL_TRUE && count > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
      queryDevices(count, devices.data(), &count);
      int index = 0;
      if (const char* env = std::getenv("LASER_EGL_DEVICE")) index = std::atoi(env);
      if (index < 0 || index >= count) index = 0;
      EGLDisplay display = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[std::size_t(index)], nullptr);
      if (tryInit(display, "EGL device")) return OpenedDisplay{display, "EGL device " + std::to_string(index)};
    }
  }
  EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (tryInit(display, "EGL default display")) return OpenedDisplay{display, "EGL default display"};
  return makeError(ErrorCode::Unsupported, "no EGL display for headless rendering: " + tried);
}

// Software rasterisers (Mesa llvmpipe) allocate each frame's binned scene on the heap (tens of MB for
// a dense head) and free it when the frame is done. With glibc's default, adaptive thresholds that
// memory can go back to the system every frame and be faulted in again on the next one, which on a
// virtual machine costs several times the rendering itself. Freed heap memory is kept mapped instead
// (up to kRetainedHeap at the top of the heap; blocks below the maximum mmap threshold come from the
// heap). Process-wide, set once, only when the renderer is a software one.
constexpr int kRetainedHeap = 256 << 20;

void keepHeapMappedForSoftwareRendering() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (renderer == nullptr ||
        (std::strstr(renderer, "llvmpipe") == nullptr && std::strstr(renderer, "softpipe") == nullptr))
      return;
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, kRetainedHeap);
  });
#endif
}

class EglContext final : public RenderContext {
 public:
  EglContext(EGLDisplay display, EGLContext context, EGLSurface surface, std::string platform)
      : m_display(display), m_context(context), m_surface(surface), m_platform(std::move(platform)) {}

  ~EglContext() override {
    if (eglGetCurrentContext() == m_context) eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (m_surface != EGL_NO_SURFACE) eglDestroySurface(m_display, m_surface);
    eglDestroyContext(m_display, m_context);
    releaseDisplay(m_display);
  }

  Expected<void> makeCurrent() override {
    if (eglMakeCurrent(m_display, m_surface, m_surface, m_context) != EGL_TRUE)
      return makeError(ErrorCode::Io, eglErrorText("eglMakeCurrent"));
    return {};
  }

  std::string description() const override {
    std::string text = m_platform;
    if (eglGetCurrentContext() == m_context) {
      const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
      text += std::string(": ") + (renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
    }
    return text;
  }

 private:
  EGLDisplay m_display;
  EGLContext m_context;
  EGLSurface m_surface;
  std::string m_platform;
};

}  // namespace

Expected<std::unique_ptr<RenderContext>> createHeadlessContext() {
  auto opened = openDisplay();
  if (!opened) return tl::unexpected(opened.error());
  const EGLDisplay display = opened->display;
  retainDisplay(display);
  auto fail = [&](ErrorCode code, const std::string& message) {
    releaseDisplay(display);
    return makeError(code, message);
  };

  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail(ErrorCode::Unsupported, eglErrorText("eglBindAPI(OpenGL)"));
  const char* displayExtensions = eglQueryString(display, EGL_EXTENSIONS);
  const bool surfaceless = hasExtension(displayExtensions, "EGL_KHR_surfaceless_context");

  const EGLint configAttribs[] = {EGL_SURFACE_TYPE,
                                  surfaceless ? 0 : EGL_PBUFFER_BIT,
                                  EGL_RENDERABLE_TYPE,
                                  EGL_OPENGL_BIT,
                                  EGL_RED_SIZE,
                                  8,
                                  EGL_GREEN_SIZE,
                                  8,
                                  EGL_BLUE_SIZE,
                                  8,
                                  EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configCount = 0;
  if (eglChooseConfig(display, configAttribs, &config, 1, &configCount) != EGL_TRUE || configCount < 1) {
    if (!surfaceless || !hasExtension(displayExtensions, "EGL_KHR_no_config_context"))
      return fail(ErrorCode::Unsupported, "no EGL config for desktop OpenGL");
    config = EGL_NO_CONFIG_KHR;
  }

  const EGLint contextAttribs[] = {
      EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  const EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
  if (context == EGL_NO_CONTEXT) return fail(ErrorCode::Unsupported, eglErrorText("eglCreateContext(OpenGL 3.3 core)"));

  EGLSurface surface = EGL_NO_SURFACE;
  if (!surfaceless) {
    const EGLint pbufferAttribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    surface = eglCreatePbufferSurface(display, config, pbufferAttribs);
    if (surface == EGL_NO_SURFACE) {
      eglDestroyContext(display, context);
      return fail(ErrorCode::Unsupported, eglErrorText("eglCreatePbufferSurface"));
    }
  }

  auto result = std::make_unique<EglContext>(display, context, surface, opened->platform);
  if (auto current = result->makeCurrent(); !current) return tl::unexpected(current.error());
  keepHeapMappedForSoftwareRendering();
  // Drain errors left by context creation, so that the first check of the caller is its own.
  for (int i = 0; i < 8 && glGetError() != GL_NO_ERROR; ++i) {
  }
  return std::unique_ptr<RenderContext>(std::move(result));
}

}  // namespace skinlaser::render
