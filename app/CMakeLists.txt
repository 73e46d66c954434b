# The single executable `skinlaser` with its subcommands.
add_executable(skinlaser
  main.cpp
  cmd_snapshot.cpp
  cmd_config.cpp
  cmd_demo.cpp
  cmd_sim.cpp
  cmd_segment.cpp
  cmd_plan.cpp
)
target_link_libraries(skinlaser PRIVATE skinlaser::pipeline skinlaser::devices skinlaser::render skinlaser::simcell CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(skinlaser PRIVATE
  SKINLASER_VERSION="${PROJECT_VERSION}")
add_dependencies(skinlaser skinlaser_assets)
install(TARGETS skinlaser RUNTIME DESTINATION bin)
