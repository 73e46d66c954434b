#pragma once
// The start of a simulated scan without the robot: the head seated at T_B_H rendered from 0.45 m in front
// of it, the face and its pose found there (dlib, eqs. 1-2), and the scan's viewpoints planned around it.
// Shared by the reconstruction test and the registration benchmark.
#include "pipeline/face_landmarks.hpp"
#include "pipeline/face_pose.hpp"
#include "pipeline/scan_viewpoints.hpp"
#include "sim/sim_camera_renderer.hpp"

namespace skinlaser::test {

struct SimulatedViewpoints {
  Pose T_B_F = Pose::Identity();
  ViewpointPlan plan;
};

inline Expected<SimulatedViewpoints> planSimulatedViewpoints(sim::SimCameraRenderer& renderer,
                                                             const FaceLandmarker& landmarker,
                                                             const CameraIntrinsics& K, const Pose& T_B_H,
                                                             const Pose& T_E_C, int count) {
  const Pose T_B_C0 =
      T_B_H * makePose(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), Eigen::Vector3d(0, 0, 0.45));
  auto first = renderer.render(T_B_C0, T_B_H, 7);
  if (!first) return tl::unexpected(first.error());
  auto face = landmarker.detectPrimary(first->color);
  if (!face) return tl::unexpected(face.error());
  auto pose = estimateFacePose(face->face.landmarks, first->depth, K);
  if (!pose) return tl::unexpected(pose.error());
  SimulatedViewpoints out;
  out.T_B_F = T_B_C0 * pose->T_C_F;
  ViewpointParams vp;
  vp.count = count;
  vp.angle = 20 * 3.14159265358979323846 / 180.0;
  vp.distance = 0.40;
  vp.T_E_C = T_E_C;
  vp.seed = {0, -1.57, 1.57, -1.57, -1.57, 0};
  auto plan = planViewpoints(out.T_B_F, vp);
  if (!plan) return tl::unexpected(plan.error());
  out.plan = std::move(*plan);
  return out;
}

}  // namespace skinlaser::test
