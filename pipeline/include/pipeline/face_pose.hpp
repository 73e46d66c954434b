#pragma once
// The pose of the face in the camera frame from the eyes, as the paper (section III-A, eqs. 1-2):
//   d_r, d_l   the centres of the patient's right eye (landmarks 36-41) and left eye (42-47), back-projected
//              with the depth image into the camera frame C;
//   r_F        = (d_l + d_r) / 2                                       the face's origin;
//   alpha_F    = (d_r - r_F) / |d_r - r_F|                             x: towards the right eye;
//   beta_F     = ([0 0 1]^T x alpha_F) / |...|                         y: across the optical axis (up);
//   gamma_F    = (alpha_F x beta_F) / |...|                            z: into the face, about the view axis;
//   T_C_F      = [alpha beta gamma | r_F],  T_B_F = T_B_E T_E_C T_C_F.
// An eye's depth is the median of the valid depths (within [minDepth, maxDepth]) of small windows around
// its six landmarks and its centre, so a few missing or wild pixels around the eyes (specular lids, the
// sensor's holes) do not move it.
#include <Eigen/Core>
#include <array>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/error.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/image.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

struct FacePoseParams {
  int window = 2;                 ///< px: depth samples within this many pixels of each eye landmark and centre
  double minDepth = 0.15;         ///< m: depths outside [minDepth, maxDepth] are invalid (0 always is)
  double maxDepth = 2.0;          ///< m
  int minSamples = 5;             ///< valid depth samples an eye needs
  double minEyeDistance = 0.035;  ///< m: the eye centres' distance must be plausible (adults: about 0.06)
  double maxEyeDistance = 0.09;   ///< m
};

struct FacePose {
  Pose T_C_F = Pose::Identity();
  Eigen::Vector3d rightEye = Eigen::Vector3d::Zero();  ///< d_r, m in C
  Eigen::Vector3d leftEye = Eigen::Vector3d::Zero();   ///< d_l, m in C
  std::array<int, 2> samples{};                        ///< valid depth samples used (right, left eye)
};

/// `depth`: millimetres, 0 = invalid, registered to the colour image the landmarks come from, with
/// intrinsics K. Errors: landmarks off the image or not finite, too few valid depths at an eye, an
/// implausible eye distance, the eyes aligned with the optical axis.
Expected<FacePose> estimateFacePose(const Landmarks2d& landmarks, const Image16& depth, const CameraIntrinsics& K,
                                    const FacePoseParams& params = {});

/// The paper's eq. 2 rotation from the two eye centres in C (no depth image): for tests and re-use.
Expected<Pose> facePoseFromEyes(const Eigen::Vector3d& rightEye, const Eigen::Vector3d& leftEye);

/// T_B_F = T_B_E T_E_C T_C_F.
inline Pose faceInBase(const Pose& T_B_E, const Pose& T_E_C, const Pose& T_C_F) {
  return T_B_E * T_E_C * T_C_F;
}

}  // namespace skinlaser
