# skinlaser::pipeline: pure data types and processing steps. No GL, no ImGui, no sockets.
add_library(skinlaser_pipeline
  src/error.cpp
  src/cloud.cpp
  src/cloud_filters.cpp
  src/cloud_io.cpp
  src/ply_io.cpp
  src/pcd_io.cpp
  src/transform.cpp
  src/ur_pose.cpp
  src/ur5_kinematics.cpp
  src/linear_move.cpp
  src/shot_to_shot_move.cpp
  src/shot_reachability.cpp
  src/treatment_motion.cpp
  src/laser_params.cpp
  src/cell_config.cpp
  src/image_io.cpp
  src/mesh_load.cpp
  src/mesh_ops.cpp
  src/mesh_glb_write.cpp
  src/mesh_sampling.cpp
  src/face_landmarks.cpp
  src/face_pose.cpp
  src/assets.cpp
  src/point_index.cpp
  src/coverage.cpp
  src/safety_zone.cpp
  src/shot_zones.cpp
  src/tool_pose.cpp
  src/face_regions.cpp
  src/reconstruction.cpp
  src/region_raster.cpp
  src/registration_colored.cpp
  src/registration_point_to_plane.cpp
  src/rgbd_cloud.cpp
  src/surface_lattice.cpp
  src/rim_chain.cpp
  src/shot_disk.cpp
  src/shot_rows.cpp
  src/lattice_search.cpp
  src/shot_layout.cpp
  src/shot_relaxation.cpp
  src/shot_plan.cpp
  src/json_geometry.cpp
  src/plan_json.cpp
  src/scan_frontal.cpp
  src/scan_segmentation.cpp
  src/scan_reconstruction.cpp
  src/scan_viewpoints.cpp
  src/screen_selection.cpp
  src/paper_spath.cpp
)
add_library(skinlaser::pipeline ALIAS skinlaser_pipeline)
# Eigen is parsed once per library into a precompiled header (most files use it).
target_precompile_headers(skinlaser_pipeline PRIVATE <Eigen/Core> <Eigen/Geometry> <vector> <string>)
target_include_directories(skinlaser_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skinlaser_pipeline
  PUBLIC Eigen3::Eigen tl::expected skinlaser::options
  PRIVATE ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FEATURES_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_REGISTRATION_LIBRARIES} ${PCL_COMMON_LIBRARIES} ${OpenCV_LIBS} assimp::assimp nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX dlib::dlib liblzf::liblzf PkgConfig::TOMLPP)
set_source_files_properties(src/assets.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKINLASER_BUILD_ASSET_DIR=\"${SKINLASER_ASSET_DIR}\";SKINLASER_INSTALL_ASSET_DIR=\"${CMAKE_INSTALL_PREFIX}/share/skinlaser\"")
# PCL headers only in src/cloud_filters.cpp and src/registration_point_to_plane.cpp.
target_include_directories(skinlaser_pipeline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
