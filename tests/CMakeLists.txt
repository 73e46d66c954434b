# Tests: unit (pure functions), gl (render with EGL, compare to golden PNGs), integration (processes
# talking over TCP). Every test binary is registered with ctest; gtest_discover_tests lists each case.
include(GoogleTest)

set(LASER_TEST_DATA ${SKINLASER_SHARED_DATA_DIR})
set(LASER_GOLDEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/golden)
set(LASER_TEST_OUT ${CMAKE_BINARY_DIR}/test-output)
file(MAKE_DIRECTORY ${LASER_TEST_OUT})

function(laser_add_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Eigen3::Eigen
    nlohmann_json::nlohmann_json skinlaser::options)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${name} PRIVATE
    LASER_TEST_DATA="${LASER_TEST_DATA}" LASER_GOLDEN_DIR="${LASER_GOLDEN_DIR}"
    LASER_TEST_OUT="${LASER_TEST_OUT}" LASER_ASSET_DIR="${SKINLASER_ASSET_DIR}"
    LASER_BINARY="$<TARGET_FILE:skinlaser>")
  # Every test includes GoogleTest and Eigen; most include nlohmann/json. They are parsed once, into the
  # first test's precompiled header, which the others reuse (their flags and definitions are the same).
  get_property(pch_owner GLOBAL PROPERTY LASER_TEST_PCH_OWNER)
  if(pch_owner)
    target_precompile_headers(${name} REUSE_FROM ${pch_owner})
  else()
    target_precompile_headers(${name} PRIVATE
      <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <filesystem> <string> <vector>)
    set_property(GLOBAL PROPERTY LASER_TEST_PCH_OWNER ${name})
  endif()
  # SERIAL: each of these tests runs a simulated cell and drives its robot through the real driver (the
  # scans, the console, the dry runs, the driver's own streaming tests), and ctest runs it with no other
  # test beside it. The test machine is a VM whose two vCPUs are each stopped for a whole 100 ms period,
  # once every second or two, while both are busy (measured with a SCHED_FIFO thread pinned to each CPU
  # and waking every 2 ms: with one CPU busy no wake-up came more than 20 ms late in 10 s; with both busy,
  # 11 came 98 to 100 ms late). No thread priority helps against that: the host's 100 Hz RTDE keepalive,
  # on a stopped vCPU, stays silent beyond the controller's 10 Hz watchdog, which then stops the robot as
  # it must. A scan with its simulated cell keeps the CPUs busy only at times; another test beside it
  # keeps them busy throughout.
  if(T_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE LABELS "${T_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

laser_add_test(pipeline_core_test
  SOURCES unit/ur_pose_test.cpp unit/laser_params_test.cpp unit/cloud_test.cpp unit/json_geometry_test.cpp
          unit/text_format_test.cpp
          unit/plan_json_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(mesh_test
  SOURCES unit/mesh_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(scan_steps_test
  SOURCES unit/face_landmarks_test.cpp unit/face_pose_test.cpp unit/scan_viewpoints_test.cpp
          unit/reconstruction_steps_test.cpp unit/registration_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(render_test
  SOURCES unit/render_camera_test.cpp unit/image_compare_test.cpp unit/plan_markers_test.cpp unit/touch_gesture_test.cpp
  LIBS skinlaser::render LABELS unit)
if(LASER_BUILD_GL_TESTS)
  laser_add_test(render_gltest
    SOURCES gl/render_context_gltest.cpp gl/render_draw_gltest.cpp gl/render_snapshot_gltest.cpp
    LIBS skinlaser::render skinlaser::pipeline LABELS gl)
  laser_add_test(builtin_head_gltest
    SOURCES gl/builtin_head_gltest.cpp
    LIBS skinlaser::render skinlaser::pipeline nlohmann_json::nlohmann_json LABELS gl)
  add_dependencies(builtin_head_gltest skinlaser_assets)
  laser_add_test(lee_perry_smith_plan_gltest
    SOURCES gl/lee_perry_smith_plan_gltest.cpp
    LIBS skinlaser::render skinlaser::pipeline LABELS gl)
  laser_add_test(reconstruction_gltest
    SOURCES gl/reconstruction_gltest.cpp
    LIBS skinlaser::simcell skinlaser::render skinlaser::pipeline LABELS gl)
  add_dependencies(reconstruction_gltest skinlaser_assets)
  laser_add_test(sim_camera_gltest
    SOURCES gl/sim_camera_gltest.cpp
    LIBS skinlaser::simcell skinlaser::render skinlaser::pipeline LABELS gl)
  add_dependencies(sim_camera_gltest skinlaser_assets)
endif()
laser_add_test(cell_config_test
  SOURCES unit/cell_config_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(cloud_io_test
  SOURCES unit/ply_io_test.cpp unit/pcd_io_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(rgbd_recording_test
  SOURCES unit/rgbd_recording_test.cpp
  LIBS skinlaser::devices nlohmann_json::nlohmann_json LABELS unit)
laser_add_test(sim_camera_protocol_test
  SOURCES unit/sim_camera_protocol_test.cpp
  LIBS skinlaser::devices LABELS unit)
if(LASER_HAVE_OPENNI2)
  laser_add_test(openni2_camera_test
    SOURCES unit/openni2_camera_test.cpp
    LIBS skinlaser::devices LABELS unit)
endif()
laser_add_test(ur5_kinematics_test
  SOURCES unit/ur5_kinematics_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(linear_move_test
  SOURCES unit/linear_move_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(sim_robot_test
  SOURCES unit/sim_robot_test.cpp unit/sim_robot_safety_test.cpp
  LIBS skinlaser::simcell LABELS unit)

laser_add_test(cli_test
  SOURCES integration/cli_test.cpp
  LIBS skinlaser::pipeline LABELS integration SERIAL)  # Cli.Demo* runs a whole scan
add_dependencies(cli_test skinlaser)
laser_add_test(tof10120_test
  SOURCES unit/tof10120_test.cpp
  LIBS skinlaser::devices LABELS unit)
laser_add_test(realtime_thread_test
  SOURCES unit/realtime_thread_test.cpp
  LIBS skinlaser::devices LABELS unit)
laser_add_test(sim_laser_test
  SOURCES unit/sim_laser_test.cpp
  LIBS skinlaser::simcell nlohmann_json::nlohmann_json LABELS unit)
laser_add_test(sim_sensors_test
  SOURCES unit/sim_sensors_test.cpp
  LIBS skinlaser::simcell LABELS unit)
laser_add_test(laser_tof_tracker_test
  SOURCES integration/laser_tof_tracker_test.cpp
  LIBS skinlaser::simcell LABELS integration)
laser_add_test(ur_primary_protocol_test
  SOURCES unit/ur_primary_protocol_test.cpp unit/ur_control_script_test.cpp
  LIBS skinlaser::devices LABELS unit)
laser_add_test(rtde_protocol_test
  SOURCES unit/rtde_protocol_test.cpp
  LIBS skinlaser::devices LABELS unit)
laser_add_test(rtde_loopback_test
  SOURCES integration/rtde_loopback_test.cpp integration/rtde_loopback_faults_test.cpp
  LIBS skinlaser::simcell LABELS integration)
if(LASER_BUILD_BENCHMARKS)
  add_executable(rtde_rate_bench bench/rtde_rate_bench.cpp)
  target_link_libraries(rtde_rate_bench PRIVATE skinlaser::simcell benchmark::benchmark skinlaser::options)
endif()
if(LASER_BUILD_BENCHMARKS)
  add_executable(sim_camera_bench bench/sim_camera_bench.cpp)
  target_link_libraries(sim_camera_bench PRIVATE skinlaser::simcell skinlaser::render skinlaser::pipeline
    benchmark::benchmark skinlaser::options)
  target_compile_definitions(sim_camera_bench PRIVATE LASER_TEST_DATA="${LASER_TEST_DATA}")
  add_dependencies(sim_camera_bench skinlaser_assets)
endif()
if(LASER_BUILD_BENCHMARKS AND LASER_BUILD_GL_TESTS)
  # Our ICP against Open3D 0.16's (Debian python3-open3d, only importable by /usr/bin/python3) on rendered views.
  add_executable(registration_bench bench/registration_bench.cpp)
  target_include_directories(registration_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(registration_bench PRIVATE skinlaser::simcell skinlaser::render skinlaser::pipeline
    nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX skinlaser::options)
  target_compile_definitions(registration_bench PRIVATE
    LASER_BENCH_OUT="${LASER_TEST_OUT}/registration_bench"
    LASER_OPEN3D_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/open3d_registration.py"
    LASER_PEER_PYTHON="/usr/bin/python3")
  add_dependencies(registration_bench skinlaser_assets)
endif()
laser_add_test(ur_primary_dashboard_test
  SOURCES integration/ur_primary_dashboard_test.cpp integration/script_stream_test.cpp
  LIBS skinlaser::simcell LABELS integration)
laser_add_test(ur_robot_sim_test
  SOURCES integration/ur_robot_sim_test.cpp
  LIBS skinlaser::devices nlohmann_json::nlohmann_json LABELS integration SERIAL)
add_dependencies(ur_robot_sim_test skinlaser)
laser_add_test(scan_cli_test
  SOURCES integration/scan_cli_test.cpp
  LIBS skinlaser::devices skinlaser::pipeline nlohmann_json::nlohmann_json LABELS integration SERIAL)
add_dependencies(scan_cli_test skinlaser skinlaser_assets)
laser_add_test(gui_test
  SOURCES integration/gui_test.cpp
  LIBS skinlaser::pipeline LABELS integration gui SERIAL)
add_dependencies(gui_test skinlaser skinlaser_assets)
laser_add_test(dry_run_test
  SOURCES integration/dry_run_test.cpp
  LIBS skinlaser::app LABELS integration SERIAL)
add_dependencies(dry_run_test skinlaser)
laser_add_test(cell_monitor_test
  SOURCES integration/cell_monitor_test.cpp
  LIBS skinlaser::app LABELS integration)
add_dependencies(cell_monitor_test skinlaser)
laser_add_test(task_runner_test
  SOURCES unit/task_runner_test.cpp
  LIBS skinlaser_console LABELS unit)
laser_add_test(thread_per_client_server_test
  SOURCES unit/thread_per_client_server_test.cpp
  LIBS skinlaser::simcell LABELS unit)
if(LASER_BUILD_BENCHMARKS)
  add_executable(path_following_bench bench/path_following_bench.cpp)
  target_link_libraries(path_following_bench PRIVATE skinlaser::simcell skinlaser::devices benchmark::benchmark
    skinlaser::options)
  target_include_directories(path_following_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  add_dependencies(path_following_bench skinlaser_assets)
endif()
laser_add_test(cell_layout_test
  SOURCES unit/cell_layout_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(coverage_test
  SOURCES unit/coverage_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(safety_zone_test
  SOURCES unit/safety_zone_test.cpp unit/shot_roll_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(tool_pose_test
  SOURCES unit/tool_pose_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(face_regions_test
  SOURCES unit/face_regions_test.cpp
  LIBS skinlaser::pipeline nlohmann_json::nlohmann_json LABELS unit)
add_dependencies(face_regions_test skinlaser_assets)
laser_add_test(point_index_test
  SOURCES unit/point_index_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(shot_layout_test
  SOURCES unit/shot_layout_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(shot_plan_test
  SOURCES unit/shot_plan_test.cpp
  LIBS skinlaser::pipeline nlohmann_json::nlohmann_json LABELS unit)
add_dependencies(shot_plan_test skinlaser_assets)
laser_add_test(shot_plan_wrist_test
  SOURCES unit/shot_plan_wrist_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(plan_cli_test
  SOURCES integration/plan_cli_test.cpp
  LIBS skinlaser::pipeline nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(plan_cli_test skinlaser skinlaser_assets)
if(LASER_BUILD_BENCHMARKS)
  add_executable(plan_bench bench/plan_bench.cpp)
  target_link_libraries(plan_bench PRIVATE skinlaser::pipeline benchmark::benchmark nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
    skinlaser::options)
  target_include_directories(plan_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(plan_bench PRIVATE LASER_ASSET_DIR="${SKINLASER_ASSET_DIR}")
  add_dependencies(plan_bench skinlaser_assets)
  add_executable(lasso_bench bench/lasso_bench.cpp)
  target_link_libraries(lasso_bench PRIVATE skinlaser::pipeline benchmark::benchmark skinlaser::options)
  add_dependencies(lasso_bench skinlaser_assets)
  add_executable(bench_cloud bench/bench_cloud.cpp)
  target_link_libraries(bench_cloud PRIVATE skinlaser::pipeline skinlaser::options)
  add_dependencies(bench_cloud skinlaser_assets)
endif()
laser_add_test(screen_selection_test
  SOURCES unit/screen_selection_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
laser_add_test(paper_spath_test
  SOURCES unit/paper_spath_test.cpp
  LIBS skinlaser::pipeline LABELS unit)
