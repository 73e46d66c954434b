# skinlaser::devices: drivers for the robot, camera, laser and sensors. No GL, no ImGui.
add_library(skinlaser_devices
  src/tcp_socket.cpp
  src/rtde_protocol.cpp
  src/rtde_protocol_fields.cpp
  src/rtde_variables.cpp
  src/rtde_client.cpp
  src/rtde_client_api.cpp
  src/rtde_client_reader.cpp
  src/realtime_thread.cpp
  src/laser_protocol.cpp
  src/laser_control_client.cpp
  src/robot_io_laser.cpp
  src/serial_port.cpp
  src/tof10120.cpp
  src/head_tracker.cpp
  src/rgbd_camera.cpp
  src/sim_camera_protocol.cpp
  src/sim_camera_client.cpp
  src/rgbd_frame_files.cpp
  src/rgbd_recording.cpp
  src/camera_factory.cpp
  src/ur_primary_protocol.cpp
  src/ur_primary_encode.cpp
  src/ur_primary_client.cpp
  src/ur_dashboard_client.cpp
  src/ur_control_script.cpp
  src/ur_robot.cpp
  src/ur_robot_commands.cpp
)
add_library(skinlaser::devices ALIAS skinlaser_devices)
target_link_libraries(skinlaser_devices PRIVATE nlohmann_json::nlohmann_json)
# OpenNI2 camera backend (Orbbec Astra through Orbbec's OpenNI2 driver): AUTO builds it when
# libopenni2-dev is found; without it openOpenNi2Camera() returns Unsupported.
set(LASER_WITH_OPENNI2 AUTO CACHE STRING "OpenNI2 camera backend: AUTO, ON or OFF")
set_property(CACHE LASER_WITH_OPENNI2 PROPERTY STRINGS AUTO ON OFF)
set(LASER_HAVE_OPENNI2 OFF)
if(NOT LASER_WITH_OPENNI2 STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  pkg_check_modules(OPENNI2 QUIET IMPORTED_TARGET libopenni2)
  if(OPENNI2_FOUND)
    target_link_libraries(skinlaser_devices PRIVATE PkgConfig::OPENNI2)
    set(LASER_HAVE_OPENNI2 ON)
  else()
    find_path(OPENNI2_INCLUDE_DIR OpenNI.h PATHS /usr/include/openni2)
    find_library(OPENNI2_LIBRARY OpenNI2)
    if(OPENNI2_INCLUDE_DIR AND OPENNI2_LIBRARY)
      target_include_directories(skinlaser_devices PRIVATE ${OPENNI2_INCLUDE_DIR})
      target_link_libraries(skinlaser_devices PRIVATE ${OPENNI2_LIBRARY})
      set(LASER_HAVE_OPENNI2 ON)
    endif()
  endif()
  if(NOT LASER_HAVE_OPENNI2 AND LASER_WITH_OPENNI2 STREQUAL "ON")
    message(FATAL_ERROR "LASER_WITH_OPENNI2=ON but OpenNI2 was not found (apt-get install libopenni2-dev)")
  endif()
endif()
if(LASER_HAVE_OPENNI2)
  target_sources(skinlaser_devices PRIVATE src/openni2_camera.cpp)
else()
  target_sources(skinlaser_devices PRIVATE src/openni2_camera_unavailable.cpp)
endif()
set(LASER_HAVE_OPENNI2 ${LASER_HAVE_OPENNI2} PARENT_SCOPE)
message(STATUS "OpenNI2 camera backend: ${LASER_HAVE_OPENNI2}")
target_include_directories(skinlaser_devices PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinlaser_devices PUBLIC skinlaser::pipeline Threads::Threads skinlaser::options)

# skinlaser::simcell: the simulated treatment cell (`skinlaser sim`), its own target; it may use
# skinlaser::render for the simulated camera.
add_subdirectory(sim)
