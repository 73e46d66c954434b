# skinlaser::render: OpenGL drawing of clouds and meshes (headless EGL backend, GLFW window backend with
# Dear ImGui on it), camera maths and image comparison. Only render/src/ includes GL, EGL, GLFW or X11 headers.
add_library(skinlaser_render
  src/camera.cpp
  src/image_compare.cpp
  src/gl_util.cpp
  src/egl_context.cpp
  src/offscreen_target.cpp
  src/point_cloud_drawable.cpp
  src/mesh_drawable.cpp
  src/snapshot.cpp
  src/plan_markers.cpp
  src/region_colours.cpp
  src/window.cpp
  src/x11_touch.cpp
  src/touch_gesture.cpp
)
find_package(X11 REQUIRED)
add_library(skinlaser::render ALIAS skinlaser_render)
target_include_directories(skinlaser_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinlaser_render
  PUBLIC skinlaser::pipeline
  PUBLIC PkgConfig::IMGUI
  PRIVATE OpenGL::OpenGL OpenGL::EGL glfw X11::X11 X11::Xi)
