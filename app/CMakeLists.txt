# The worker layer (tasks that drive the devices and run the pipeline, never touching the UI) ...
add_library(skinlaser_app STATIC
  worker/scan_task.cpp
  worker/task_runner.cpp
  worker/dry_run_task.cpp
  worker/plan_task.cpp
  worker/cell_monitor.cpp
)
add_library(skinlaser::app ALIAS skinlaser_app)
target_include_directories(skinlaser_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(skinlaser_app PUBLIC skinlaser::pipeline skinlaser::devices PRIVATE nlohmann_json::nlohmann_json)

# The operator console (Dear ImGui on the render library's window): panels and the 3D view, on the UI
# thread; its long work goes to the worker layer.
add_library(skinlaser_console STATIC
  gui/console.cpp
  gui/cloud_view.cpp
  gui/clean_tool.cpp
  gui/custom_region.cpp
  gui/plan_step.cpp
)
target_link_libraries(skinlaser_console PUBLIC skinlaser::app skinlaser::render skinlaser::pipeline)

# ... and the single executable `skinlaser` with its subcommands.
add_executable(skinlaser
  main.cpp
  cmd_snapshot.cpp
  cmd_config.cpp
  cmd_demo.cpp
  cmd_sim.cpp
  cmd_segment.cpp
  cmd_plan.cpp
  cmd_scan.cpp
  cmd_reconstruct.cpp
  cmd_gui.cpp
  cmd_dry_run.cpp
)
target_link_libraries(skinlaser PRIVATE skinlaser_console skinlaser::app skinlaser::pipeline skinlaser::devices skinlaser::render skinlaser::simcell CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(skinlaser PRIVATE
  SKINLASER_VERSION="${PROJECT_VERSION}")
# CLI11 (2.1, header-only) costs each file that includes it ~20 s of code generation: the subcommands
# are compiled as two unity files, so it is generated twice instead of eleven times.
set_target_properties(skinlaser PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
add_dependencies(skinlaser skinlaser_assets)
install(TARGETS skinlaser RUNTIME DESTINATION bin)
