#pragma once
// The frontal view of a scan, as the segmentation needs it: the camera's intrinsics and pose T_B_C when
// the face was seen from the front, and dlib's 68 landmarks in that image. Kept in the scan folder's
// scan.json under "frontal" (docs/plan_format.md); the cloud of the scan is cloud.ply beside it.
#include <string>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/error.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

struct ScanFrontal {
  CameraIntrinsics intrinsics;
  Pose T_B_C = Pose::Identity();
  Landmarks2d landmarks{};  ///< px, in the frontal colour image
};

/// Reads "frontal" from `dir`/scan.json. Errors name the file and the field (missing, not a number,
/// not 68 landmarks, a pose that is not rigid, intrinsics out of range).
Expected<ScanFrontal> readScanFrontal(const std::string& dir);
/// Writes (or replaces) "frontal" in `dir`/scan.json, keeping its other fields; through a temporary file.
Expected<void> writeScanFrontal(const std::string& dir, const ScanFrontal& frontal);

}  // namespace skinlaser
