// GLFW window backend of the render interface, with Dear ImGui's GLFW and OpenGL 3 backends on it.
#include "render/window.hpp"

// clang-format off
#include "gl_util.hpp"  // the GL 3.3 core API first: GLFW must not pull in the legacy GL header
#define GLFW_INCLUDE_NONE
#include <algorithm>
#include <GLFW/glfw3.h>
// clang-format on
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <filesystem>
#include <string>

#include "x11_touch.hpp"

namespace skinlaser::render {
namespace {

std::string g_lastGlfwError;

void onGlfwError(int code, const char* text) {
  g_lastGlfwError = std::string(text ? text : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}

class GlfwWindow final : public Window {
 public:
  explicit GlfwWindow(GLFWwindow* window) : m_window(window) {
    std::string why;
    m_touch = detail::X11Touch::open(why);
    m_touchInput = m_touch ? m_touch->description() : why;
  }
  ~GlfwWindow() override {
    glfwMakeContextCurrent(m_window);
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(m_window);
    glfwTerminate();
  }

  Expected<void> makeCurrent() override {
    glfwMakeContextCurrent(m_window);
    return {};
  }
  std::string description() const override {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return std::string("GLFW window: ") + (renderer ? renderer : "?") + ", OpenGL " + (version ? version : "?");
  }
  bool shouldClose() const override { return glfwWindowShouldClose(m_window) != 0; }
  void requestClose() override { glfwSetWindowShouldClose(m_window, GLFW_TRUE); }
  void pollEvents(double seconds) override {
    // The touch connection does not wake GLFW's wait: while a finger is down, wait a frame at most.
    if (m_touch && m_touch->fingersDown()) seconds = std::min(seconds, 1.0 / 60.0);
    if (seconds > 0) {
      glfwWaitEventsTimeout(seconds);
    } else {
      glfwPollEvents();
    }
    if (m_touch && m_touch->poll()) m_touchInput = m_touch->description();
  }
  std::vector<TouchPoint> touches() const override {
    if (!m_touch) return {};
    int x = 0, y = 0;
    glfwGetWindowPos(m_window, &x, &y);
    std::vector<TouchPoint> out = m_touch->touches();
    for (TouchPoint& t : out) t.position -= Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y));
    return out;
  }
  const std::string& touchInput() const override { return m_touchInput; }
  Eigen::Vector2i framebufferSize() const override {
    int w = 0, h = 0;
    glfwGetFramebufferSize(m_window, &w, &h);
    return {w, h};
  }
  void beginFrame(const Eigen::Vector4f& c) override {
    const Eigen::Vector2i size = framebufferSize();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, size.x(), size.y());
    glClearColor(c[0], c[1], c[2], c[3]);
    glDepthMask(GL_TRUE);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
  }
  void setViewport(int left, int top, int width, int height) override {
    const Eigen::Vector2i size = framebufferSize();
    glViewport(left, size.y() - top - height, width, height);
  }
  void fillRect(int left, int top, int width, int height, const Eigen::Vector3f& colour) override {
    if (width <= 0 || height <= 0) return;
    const Eigen::Vector2i size = framebufferSize();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glEnable(GL_SCISSOR_TEST);
    glScissor(left, size.y() - top - height, width, height);
    glClearColor(colour[0], colour[1], colour[2], 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
  }
  void endFrame() override {
    ImGui::Render();
    const Eigen::Vector2i size = framebufferSize();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, size.x(), size.y());
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }
  Expected<Image8> readFramebuffer() override {
    const Eigen::Vector2i size = framebufferSize();
    if (size.x() <= 0 || size.y() <= 0) return makeError(ErrorCode::InvalidArgument, "window: no framebuffer");
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, size.x(), size.y(), GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    if (auto e = gl::checkError("window: reading the framebuffer"); !e) return tl::unexpected(e.error());
    Image8 out(size.x(), size.y(), 3);
    for (int y = 0; y < size.y(); ++y) {
      const std::uint8_t* src = rgba.data() + static_cast<std::size_t>(size.y() - 1 - y) * size.x() * 4;
      for (int x = 0; x < size.x(); ++x) {
        std::uint8_t* dst = out.at(x, y);
        dst[0] = src[4 * x];
        dst[1] = src[4 * x + 1];
        dst[2] = src[4 * x + 2];
      }
    }
    return out;
  }
  void swap() override { glfwSwapBuffers(m_window); }

 private:
  std::unique_ptr<detail::X11Touch> m_touch;
  std::string m_touchInput;
  GLFWwindow* m_window;
};

}  // namespace

Expected<std::unique_ptr<Window>> Window::create(const WindowParams& params) {
  glfwSetErrorCallback(onGlfwError);
  if (glfwInit() != GLFW_TRUE) {
    return makeError(ErrorCode::Unsupported, "no display to open a window on (" + g_lastGlfwError + ")");
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, std::clamp(params.samples, 0, 16));
  GLFWwindow* window = glfwCreateWindow(params.width, params.height, params.title.c_str(), nullptr, nullptr);
  if (window == nullptr) {
    const std::string why = g_lastGlfwError;
    glfwTerminate();
    return makeError(ErrorCode::Unsupported, "window: cannot open an OpenGL 3.3 core window (" + why + ")");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(params.vsync ? 1 : 0);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is the program's, not remembered between runs
  if (!params.fontPath.empty() && std::filesystem::exists(params.fontPath)) {
    io.Fonts->AddFontFromFileTTF(params.fontPath.c_str(), params.fontSizePx);
  } else {
    io.FontGlobalScale = params.fontSizePx / 13.0f;  // the built-in font is 13 px
  }
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  return std::unique_ptr<Window>(new GlfwWindow(window));
}

}  // namespace skinlaser::render
