#include "pipeline/face_pose.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace skinlaser {

namespace {

struct EyeDepth {
  double depth = 0;  ///< m, median of the valid samples
  int samples = 0;
};

EyeDepth eyeDepth(const Landmarks2d& lm, int first, const Image16& depth, const FacePoseParams& p) {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int i = first; i < first + 6; ++i) centre += lm[static_cast<std::size_t>(i)];
  centre /= 6;
  std::vector<Eigen::Vector2d> at{centre};
  for (int i = first; i < first + 6; ++i) at.push_back(lm[static_cast<std::size_t>(i)]);
  std::vector<double> values;
  for (const Eigen::Vector2d& q : at) {
    // Landmark coordinates count from the top-left pixel's centre: pixel u covers [u - 0.5, u + 0.5).
    const int u0 = static_cast<int>(std::lround(q.x())), v0 = static_cast<int>(std::lround(q.y()));
    for (int v = v0 - p.window; v <= v0 + p.window; ++v) {
      for (int u = u0 - p.window; u <= u0 + p.window; ++u) {
        if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) continue;
        const double z = depth.at(u, v) * 1e-3;
        if (z > 0 && z >= p.minDepth && z <= p.maxDepth) values.push_back(z);
      }
    }
  }
  EyeDepth out;
  out.samples = static_cast<int>(values.size());
  if (values.empty()) return out;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  out.depth = *mid;
  return out;
}

Eigen::Vector2d eyeCentre(const Landmarks2d& lm, int first) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = first; i < first + 6; ++i) c += lm[static_cast<std::size_t>(i)];
  return c / 6;
}

}  // namespace

Expected<Pose> facePoseFromEyes(const Eigen::Vector3d& rightEye, const Eigen::Vector3d& leftEye) {
  if (!rightEye.allFinite() || !leftEye.allFinite()) {
    return makeError(ErrorCode::InvalidArgument, "face pose: an eye position is not finite");
  }
  const Eigen::Vector3d r = 0.5 * (leftEye + rightEye);
  const Eigen::Vector3d toRight = rightEye - r;
  if (toRight.norm() < 1e-6) return makeError(ErrorCode::Degenerate, "face pose: the two eyes coincide");
  const Eigen::Vector3d alpha = toRight.normalized();
  const Eigen::Vector3d zC = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = zC.cross(alpha);
  // The eyes in line with the optical axis leave beta undefined (the face seen edge-on).
  if (b.norm() < std::sin(10.0 * 3.14159265358979323846 / 180.0)) {
    return makeError(ErrorCode::Degenerate,
                     "face pose: the eyes lie along the camera's optical axis (the face is seen edge-on)");
  }
  const Eigen::Vector3d beta = b.normalized();
  const Eigen::Vector3d gamma = alpha.cross(beta).normalized();
  Eigen::Matrix3d R;
  R << alpha, beta, gamma;
  return makePose(R, r);
}

Expected<FacePose> estimateFacePose(const Landmarks2d& landmarks, const Image16& depth, const CameraIntrinsics& K,
                                    const FacePoseParams& params) {
  if (!K.valid()) return makeError(ErrorCode::InvalidArgument, "face pose: invalid camera intrinsics");
  if (depth.width != K.width || depth.height != K.height || depth.data.empty()) {
    return makeError(ErrorCode::InvalidArgument, "face pose: the depth image (" + std::to_string(depth.width) + "x" +
                                                     std::to_string(depth.height) +
                                                     ") does not match the camera's intrinsics");
  }
  for (int i = 36; i < 48; ++i) {
    const Eigen::Vector2d& q = landmarks[static_cast<std::size_t>(i)];
    if (!q.allFinite() || q.x() < -0.5 || q.y() < -0.5 || q.x() > depth.width - 0.5 || q.y() > depth.height - 0.5) {
      return makeError(ErrorCode::InvalidArgument,
                       "face pose: eye landmark " + std::to_string(i) + " is not finite or lies off the image");
    }
  }
  FacePose out;
  const EyeDepth right = eyeDepth(landmarks, 36, depth, params), left = eyeDepth(landmarks, 42, depth, params);
  out.samples = {right.samples, left.samples};
  for (const auto& [eye, name] : {std::pair{&right, "right"}, std::pair{&left, "left"}}) {
    if (eye->samples < params.minSamples) {
      return makeError(ErrorCode::NotFound, std::string("face pose: no depth around the patient's ") + name + " eye (" +
                                                std::to_string(eye->samples) +
                                                " valid samples): move the camera nearer or farther, or retry");
    }
  }
  const Eigen::Vector2d cr = eyeCentre(landmarks, 36), cl = eyeCentre(landmarks, 42);
  // Landmarks count from the top-left pixel's centre, the intrinsics from its corner.
  out.rightEye = K.backProject(cr.x() + 0.5, cr.y() + 0.5, right.depth);
  out.leftEye = K.backProject(cl.x() + 0.5, cl.y() + 0.5, left.depth);
  const double distance = (out.rightEye - out.leftEye).norm();
  if (distance < params.minEyeDistance || distance > params.maxEyeDistance) {
    return makeError(ErrorCode::Degenerate, "face pose: the eyes are " + std::to_string(distance * 1e3) +
                                                " mm apart (a face has about 60): the depth around the eyes is wrong");
  }
  auto T = facePoseFromEyes(out.rightEye, out.leftEye);
  if (!T) return tl::unexpected(T.error());
  out.T_C_F = *T;
  return out;
}

}  // namespace skinlaser
