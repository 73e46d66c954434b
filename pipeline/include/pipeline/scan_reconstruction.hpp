#pragma once
// A scan's captured views to the fused face (paper section III-A, after the capture): the face found in
// every view (dlib), its crop, the crop's coloured cloud in B by the robot's pose at the capture, then the
// registration and fusion of reconstruction.hpp. The same steps run after `skinlaser scan` captures its
// views and in `skinlaser reconstruct` on a recording.
//
// The first view is the frontal one: the face must be found there (its landmarks segment the face later).
// A side view where the detector finds no face (it is trained on frontal faces; at 40 degrees it often
// fails) is cropped where the frontal crop's points fall in it, and says so.
#include <span>
#include <string>
#include <vector>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/image.hpp"
#include "pipeline/reconstruction.hpp"
#include "pipeline/rgbd_cloud.hpp"

namespace skinlaser {

/// One captured RGB-D view and where the robot says the camera was.
struct CapturedView {
  Image8 color;                   ///< RGB
  Image16 depth;                  ///< mm, 0 = invalid, registered to color
  CameraIntrinsics K;             ///< of both images
  Pose T_B_C = Pose::Identity();  ///< T_B_E (measured) T_E_C
};

struct ScanReconstructionParams {
  FaceCropMargins margins;
  RgbdCloudParams cloud;
  ReconstructionParams reconstruction;
};

/// How a view's face crop was found.
struct ViewCrop {
  PixelRect crop;
  bool faceDetected = false;
  std::size_t facesFound = 0;  ///< > 1: the one nearest the image centre was taken
  std::size_t points = 0;      ///< valid points in the crop
  std::string note;            ///< e.g. why the frontal crop was projected
};

struct ScanReconstruction {
  Reconstruction fused;         ///< the cloud in B and every view's registration
  std::vector<ViewCrop> crops;  ///< one per view
  FaceDetection frontalFace;    ///< the frontal view's face: box and 68 landmarks
  double cropSeconds = 0;       ///< s of compute: face detection, crop and clouds of every view
  double registerSeconds = 0;   ///< s of compute: registration and fusion
};

/// The coloured cloud of each view's face crop, in B. Errors: no view, no face in the frontal view
/// (ErrorCode::NotFound with the operator's hint), a view whose images disagree with its K, a crop without
/// valid depth. `crops` and `frontalFace` are filled for the views done so far.
Expected<std::vector<ViewCloud>> cropViews(std::span<const CapturedView> views, const FaceLandmarker& landmarker,
                                           const ScanReconstructionParams& params, std::vector<ViewCrop>& crops,
                                           FaceDetection& frontalFace);

/// cropViews, then reconstructFace. Errors as those two; each names the view.
Expected<ScanReconstruction> reconstructScan(std::span<const CapturedView> views, const FaceLandmarker& landmarker,
                                             const ScanReconstructionParams& params = {});

/// One line on view `i` of a reconstruction for the operator: its points, whether the face was detected,
/// how far the registration moved it and why the robot's pose was kept, if it was.
std::string describeView(const ScanReconstruction& scan, std::size_t i);

}  // namespace skinlaser
