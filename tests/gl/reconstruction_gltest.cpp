// The scan's compute chain on the simulated camera (the Astra-like sensor model on): the built-in head
// seated in the cell, a frontal RGB-D view, dlib's landmarks and the face pose (eqs. 1-2), seven viewpoints
// around it (section III-A), each rendered, its face cropped and turned into a cloud in B with a robot
// pose that is off by 5 mm and 3 degrees (as a bad hand-eye calibration or a robot's error would make
// it), then registered and fused. Measured: how well the registration undoes the injected errors, the RMS
// distance of the fused face to the mesh, the largest hole in the face. The fused cloud is written to
// test-output (reconstruction_builtin_head.ply, and a snapshot PNG).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "face_accuracy.hpp"
#include "pipeline/assets.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/face_pose.hpp"
#include "pipeline/face_regions.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/reconstruction.hpp"
#include "pipeline/rgbd_cloud.hpp"
#include "pipeline/scan_viewpoints.hpp"
#include "render/render_context.hpp"
#include "render/snapshot.hpp"
#include "sim/sim_camera_renderer.hpp"
#include "simulated_viewpoints.hpp"

using namespace skinlaser;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Capture {
  Image8 color;
  Image16 depth;
  Pose T_B_C_true, T_B_C_robot;
};

/// What a head's reconstruction must reach.
struct Bounds {
  double registrationMm = 0.3, registrationDeg = 0.2;  ///< every view against its true pose, at the face
  double rms = 0.0005;                                 ///< m, fused face to the mesh
  double hole = 0.002;                                 ///< m, a face point's distance to the cloud; 0: not judged
};

/// The whole chain on one head mesh (in H, metres, seated at the cell's T_B_H); `name` names the outputs.
void reconstructSimulatedHead(const TriangleMesh& headMesh, const std::string& name, const Bounds& bounds) {
  auto context = render::createHeadlessContext();
  ASSERT_TRUE(context.has_value()) << context.error().message;
  const TriangleMesh* mesh = &headMesh;
  const CellConfig config = defaultCellConfig();
  const Pose T_B_H = config.sim.T_B_H;
  sim::SimCameraParams cam;  // Astra Mini S-like: 640x480, f 570 px, depth noise 4e-3 z^2
  // A diffusely lit room: the skin's colour does not change with the camera's viewpoint (the renderer's
  // headlight shading would, and colored ICP assumes it does not).
  cam.ambient = 1.0f;
  auto renderer = sim::SimCameraRenderer::create(*mesh, cam);
  ASSERT_TRUE(renderer) << renderer.error().message;
  auto landmarker = FaceLandmarker::create();
  ASSERT_TRUE(landmarker) << landmarker.error().message;
  const CameraIntrinsics& K = cam.intrinsics;

  // The face found from a first view in front of the head, 0.45 m away, and seven viewpoints around it.
  auto scan = test::planSimulatedViewpoints(*renderer, *landmarker, K, T_B_H, config.endEffector.T_E_C, 7);
  ASSERT_TRUE(scan) << scan.error().message;
  const Pose T_B_F = scan->T_B_F;
  const ViewpointPlan* viewpoints = &scan->plan;
  ASSERT_EQ(viewpoints->visit.size(), 7u);

  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  auto unit = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  std::vector<ViewCloud> views;
  std::vector<Capture> captures;
  Landmarks2d frontalLandmarks{};
  for (std::size_t i = 0; i < viewpoints->visit.size(); ++i) {
    const Pose T_B_C = viewpoints->visit[i].T_B_C;
    auto images = renderer->render(T_B_C, T_B_H, 100 + i);
    ASSERT_TRUE(images) << images.error().message;
    auto face = landmarker->detectPrimary(images->color);
    ASSERT_TRUE(face) << "view " << i << ": " << face.error().message;
    if (i == 0) frontalLandmarks = face->face.landmarks;
    auto crop = faceCrop(face->face.box, K.width, K.height);
    ASSERT_TRUE(crop) << crop.error().message;
    // The robot's idea of the camera: the frontal view right (it defines the frame), the others 5 mm and
    // 3 degrees off.
    Pose robot = T_B_C;
    if (i > 0) {
      robot = T_B_C * makePose(Eigen::AngleAxisd(3 * kDeg, unit()).toRotationMatrix(), 0.005 * unit());
    }
    auto cloud = rgbdToCloud(images->color, images->depth, K, robot, *crop);
    ASSERT_TRUE(cloud) << cloud.error().message;
    views.push_back({std::move(*cloud), robot.translation()});
    captures.push_back({images->color, images->depth, T_B_C, robot});
  }

  auto result = reconstructFace(views);
  ASSERT_TRUE(result) << result.error().message;

  // Registration: each view's corrected pose against the truth, at the face (its origin) and in angle.
  double worstMm = 0, worstDeg = 0;
  for (std::size_t i = 1; i < views.size(); ++i) {
    const ViewRegistration& r = result->views[i];
    const Pose error = r.correction * captures[i].T_B_C_robot * captures[i].T_B_C_true.inverse();
    const double mm = (error * T_B_F.translation() - T_B_F.translation()).norm() * 1e3;
    const double deg = Eigen::AngleAxisd(error.linear()).angle() / kDeg;
    const Pose injected = captures[i].T_B_C_robot * captures[i].T_B_C_true.inverse();
    std::printf(
        "view %zu (%s %+.0f deg): injected %.2f mm %.2f deg -> after registration %.3f mm %.3f deg; "
        "colored fitness %.3f rmse %.3f mm %s\n",
        i, toString(viewpoints->visit[i].kind), viewpoints->visit[i].angle / kDeg,
        (injected * T_B_F.translation() - T_B_F.translation()).norm() * 1e3,
        Eigen::AngleAxisd(injected.linear()).angle() / kDeg, mm, deg, r.colored.fitness, r.colored.rmse * 1e3,
        r.kept.c_str());
    EXPECT_TRUE(r.kept.empty()) << r.kept;
    worstMm = std::max(worstMm, mm);
    worstDeg = std::max(worstDeg, deg);
  }
  EXPECT_LT(worstMm, bounds.registrationMm);
  EXPECT_LT(worstDeg, bounds.registrationDeg);

  // Accuracy: the fused face-region points against the mesh, and the largest hole in the face.
  FrontalView frontal;
  frontal.intrinsics = K;
  frontal.T_W_C = captures[0].T_B_C_true;
  const Cloud& fused = result->cloud;
  const test::FaceAccuracy accuracy = test::faceAccuracy(fused, *mesh, T_B_H, frontalLandmarks, frontal);
  ASSERT_TRUE(accuracy.ok);
  test::printFaceAccuracy("fused", fused, accuracy);
  const Eigen::Vector3d holeInH = T_B_H.inverse() * accuracy.holeAt;
  std::printf("largest hole at (%.1f, %.1f, %.1f) mm in the head frame H\n", holeInH.x() * 1e3, holeInH.y() * 1e3,
              holeInH.z() * 1e3);
  EXPECT_GT(accuracy.facePoints, 5000u);
  EXPECT_LT(accuracy.rms, bounds.rms);
  if (bounds.hole > 0) {
    EXPECT_LT(accuracy.hole, bounds.hole);  // 2 mm: no hole wider than 4 mm
  }

  EXPECT_TRUE(writeCloud(std::string(LASER_TEST_OUT) + "/reconstruction_" + name + ".ply", fused));
  // The snapshot in the head's frame (y up, z out of the face), from the front.
  Cloud inHead = fused;
  for (SurfacePoint& p : inHead.points) {
    p.x = (T_B_H.inverse() * p.x.cast<double>()).cast<float>();
    p.n = (T_B_H.linear().transpose() * p.n.cast<double>()).cast<float>();
  }
  render::SnapshotRequest shot;
  shot.cloud = &inHead;
  shot.width = 800;
  shot.height = 800;
  auto image = render::renderSnapshot(**context, shot);
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_TRUE(writePng(std::string(LASER_TEST_OUT) + "/reconstruction_" + name + ".png", *image));
}

}  // namespace

TEST(Reconstruction, BuiltinHeadFromSevenSimulatedViewsWithRobotPoseErrors) {
  auto mesh = loadMesh(builtinHeadPath());
  ASSERT_TRUE(mesh) << mesh.error().message;
  reconstructSimulatedHead(*mesh, "builtin_head", {});
}

TEST(Reconstruction, LeePerrySmithFromSevenSimulatedViewsWithRobotPoseErrors) {
  const std::string dir = std::string(LASER_TEST_DATA) + "/head/leeperrysmith";
  if (!std::filesystem::exists(dir + "/LeePerrySmith.glb")) GTEST_SKIP() << "no " << dir;
  auto mesh = loadMesh(dir + "/LeePerrySmith.glb", {.texturePath = dir + "/Map-COL.jpg", .flipV = true});
  ASSERT_TRUE(mesh) << mesh.error().message;
  // To metres, the origin between the eyes (as lee_perry_smith_plan_gltest seats it).
  transformMesh(*mesh, 0.042, Eigen::Matrix3d::Identity(), -0.042 * Eigen::Vector3d(-0.09, 1.10, 2.59));
  // Measured: views within 0.21 mm and 0.18 degrees, RMS 0.21 mm, largest hole 1.91 mm (target 2 mm) at the
  // side of the nose.
  reconstructSimulatedHead(*mesh, "lee_perry_smith", {});
}
