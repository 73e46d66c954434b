#pragma once
// Poses and camera intrinsics in the project's JSON files (recordings, scan.json): one spelling for all.
//  - a pose T_A_B: a 4x4 array of rows, a rigid transform (rotation orthonormal to 1e-5, det +1, last row
//    0 0 0 1);
//  - intrinsics: {"width", "height", "fx", "fy", "cx", "cy"} (pixels; sizes integers, all positive but c).
// The readers' errors (ErrorCode::FileCorrupt) name what is wrong, not the file: callers prefix it.
#include <nlohmann/json.hpp>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/error.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

nlohmann::json poseToJson(const Pose& T);
Expected<Pose> poseFromJson(const nlohmann::json& j);

nlohmann::json intrinsicsToJson(const CameraIntrinsics& K);
Expected<CameraIntrinsics> intrinsicsFromJson(const nlohmann::json& j);

}  // namespace skinlaser
