add_library(skinlaser_simcell
  src/sim_robot.cpp
  src/sim_robot_commands.cpp
  src/sim_robot_control.cpp
  src/sim_robot_motion.cpp
  src/sim_robot_registers.cpp
  src/sim_robot_servo.cpp
  src/sim_laser.cpp
  src/rtde_server.cpp
  src/rtde_server_session.cpp
  src/rtde_server_stream.cpp
  src/rtde_server_outputs.cpp
  src/rtde_server_inputs.cpp
  src/sim_laser_control_server.cpp
  src/sim_robot_io.cpp
  src/mesh_raycaster.cpp
  src/sim_tof.cpp
  src/sim_head.cpp
  src/sim_head_tracker.cpp
  src/depth_sensor_model.cpp
  src/sim_camera_renderer.cpp
  src/sim_camera_server.cpp
  src/controller_messages.cpp
  src/script_stream.cpp
  src/control_program_executor.cpp
  src/script_host.cpp
  src/primary_server.cpp
  src/dashboard_server.cpp
  src/thread_per_client_server.cpp
  src/sim_cell.cpp
)
add_library(skinlaser::simcell ALIAS skinlaser_simcell)
target_include_directories(skinlaser_simcell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinlaser_simcell PUBLIC skinlaser::devices skinlaser::pipeline Threads::Threads
  skinlaser::options PRIVATE skinlaser::render)
