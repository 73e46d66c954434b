// The built-in head: real scale, and dlib's detector and 68-point predictor find its face in a
// frontal render, with the landmarks on the corresponding geometry.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "golden.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/face_pose.hpp"
#include "pipeline/mesh.hpp"
#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/offscreen_target.hpp"
#include "render/render_context.hpp"
#include "render/snapshot.hpp"

using namespace skinlaser;

namespace {

struct Rendered {
  Image8 image;
  Image16 depth;  ///< mm, as the camera gives it
  CameraIntrinsics K;
  Pose T_H_C;
};

/// Renders the head with a 640x480 pinhole camera on the head's z axis, looking at the face.
Rendered renderFrontal(const TriangleMesh& mesh, double distance, double yawDeg = 0) {
  auto ctx = render::createHeadlessContext();
  EXPECT_TRUE(ctx.has_value()) << ctx.error().message;
  Rendered r;
  r.K = CameraIntrinsics{};  // 640x480, f = 570 px (Astra-like)
  const double yaw = yawDeg * M_PI / 180;
  // Camera frame: x right, y down, z forward (towards the face).
  const Eigen::Matrix3d R_H_C = rotY(yaw) * Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix();
  r.T_H_C = makePose(R_H_C, rotY(yaw) * Eigen::Vector3d(0, -0.01, distance));
  auto target = render::OffscreenTarget::create(r.K.width, r.K.height, 4);
  EXPECT_TRUE(target.has_value());
  auto drawable = render::MeshDrawable::create(mesh);
  EXPECT_TRUE(drawable.has_value());
  target->clear({0.35f, 0.37f, 0.40f, 1.0f});
  render::ViewParams view{render::viewFromPose(r.T_H_C), render::projectionFromIntrinsics(r.K, 0.05f, 3.0f), r.K.width,
                          r.K.height};
  EXPECT_TRUE(drawable->draw(view).has_value());
  auto rgba = target->readColor();
  EXPECT_TRUE(rgba.has_value());
  auto depth = target->readDepth(0.05f, 3.0f);
  EXPECT_TRUE(depth.has_value());
  r.depth = render::toMillimetres(*depth);
  r.image = Image8(rgba->width, rgba->height, 3);
  for (std::size_t i = 0, n = std::size_t(rgba->width) * rgba->height; i < n; ++i) {
    for (int c = 0; c < 3; ++c) r.image.data[i * 3 + c] = rgba->data[i * 4 + c];
  }
  return r;
}

class BuiltinHead : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto mesh = loadMesh(std::string(LASER_ASSET_DIR) + "/builtin_head.glb");
    ASSERT_TRUE(mesh.has_value()) << mesh.error().message;
    s_mesh = new TriangleMesh(std::move(*mesh));
    std::ifstream f(std::string(LASER_ASSET_DIR) + "/builtin_head_landmarks.json");
    ASSERT_TRUE(f.good());
    const auto j = nlohmann::json::parse(f);
    ASSERT_EQ(j.at("landmarks").size(), 68u);
    for (int i = 0; i < 68; ++i) {
      s_landmarks[i] = Eigen::Vector3d(j["landmarks"][i][0].get<double>(), j["landmarks"][i][1].get<double>(),
                                       j["landmarks"][i][2].get<double>());
    }
  }
  static void TearDownTestSuite() { delete s_mesh; }
  static inline TriangleMesh* s_mesh = nullptr;
  static inline std::array<Eigen::Vector3d, 68> s_landmarks;
};

}  // namespace

TEST_F(BuiltinHead, AdultScaleAndTextured) {
  Eigen::Vector3f lo = s_mesh->vertices[0], hi = lo;
  for (const auto& v : s_mesh->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(hi.x() - lo.x(), 0.16, 0.012) << "width";
  const double chinToCrown = hi.y() - s_landmarks[8].y();
  EXPECT_NEAR(chinToCrown, 0.23, 0.01);
  EXPECT_TRUE(s_mesh->hasTexture());
  EXPECT_TRUE(s_mesh->hasUvs());
  EXPECT_TRUE(s_mesh->hasNormals());
  // Nose tip (30) in front of the eyes' inner corners (39, 42) and of the upper lip (51).
  EXPECT_GT(s_landmarks[30].z() - 0.5 * (s_landmarks[39].z() + s_landmarks[42].z()), 0.012);
  EXPECT_GT(s_landmarks[30].z() - s_landmarks[51].z(), 0.008);
  // Eye centres 63 mm apart.
  Eigen::Vector3d er = Eigen::Vector3d::Zero(), el = Eigen::Vector3d::Zero();
  for (int i = 36; i < 42; ++i) er += s_landmarks[i] / 6;
  for (int i = 42; i < 48; ++i) el += s_landmarks[i] / 6;
  EXPECT_NEAR((el - er).head<2>().norm(), 0.063, 0.001);
}

TEST_F(BuiltinHead, DlibFindsTheFaceAndLandmarksFallOnTheGeometry) {
  const Rendered r = renderFrontal(*s_mesh, 0.5);
  (void)writePng(std::string(LASER_TEST_OUT) + "/builtin_head_frontal_640x480.png", r.image);
  auto landmarker = FaceLandmarker::create();
  ASSERT_TRUE(landmarker.has_value()) << landmarker.error().message;
  const auto faces = landmarker->detectAll(r.image);
  ASSERT_EQ(faces.size(), 1u);
  const FaceDetection& face = faces[0];

  const Pose T_C_H = r.T_H_C.inverse();
  std::array<Eigen::Vector2d, 68> expected;
  for (int i = 0; i < 68; ++i) {
    // dlib's pixel (0, 0) is the centre of the top-left pixel; K's is its corner.
    expected[i] = r.K.project(T_C_H * s_landmarks[i]) - Eigen::Vector2d(0.5, 0.5);
  }
  const double iod = ((expected[36] + expected[39]) / 2 - (expected[42] + expected[45]) / 2).norm();
  double innerSum = 0, innerMax = 0, jawSum = 0;
  for (int i = 0; i < 68; ++i) {
    const double e = (face.landmarks[i] - expected[i]).norm() / iod;
    if (i <= 16) {
      jawSum += e;
    } else {
      innerSum += e;
      innerMax = std::max(innerMax, e);
    }
  }
  const double innerMean = innerSum / 51, jawMean = jawSum / 17;
  std::printf("inter-ocular %.1f px; landmark error / IOD: inner mean %.3f max %.3f, jaw mean %.3f\n", iod, innerMean,
              innerMax, jawMean);
  EXPECT_LT(innerMean, 0.05);
  EXPECT_LT(innerMax, 0.12);
  EXPECT_LT(jawMean, 0.10);
}

TEST_F(BuiltinHead, DetectedFromTurnedViewpoints) {
  auto landmarker = FaceLandmarker::create();
  ASSERT_TRUE(landmarker.has_value());
  for (double yaw : {-20.0, 20.0}) {
    const Rendered r = renderFrontal(*s_mesh, 0.5, yaw);
    EXPECT_EQ(landmarker->detectAll(r.image).size(), 1u) << "yaw " << yaw;
  }
}

TEST_F(BuiltinHead, SnapshotsMatchGoldens) {
  render::SnapshotRequest request;
  request.mesh = s_mesh;
  request.width = 640;
  request.height = 400;
  auto front = render::renderSnapshot(request);
  ASSERT_TRUE(front.has_value()) << front.error().message;
  test::expectMatchesGolden(*front, "builtin_head_front.png", 96, 0.5);
  request.yawDeg = 60;
  request.pitchDeg = 10;
  auto side = render::renderSnapshot(request);
  ASSERT_TRUE(side.has_value());
  test::expectMatchesGolden(*side, "builtin_head_yaw60_pitch10.png", 96, 0.5);
  // The sampled cloud (one point per 0.5 mm x 0.5 mm) rendered as points.
  auto cloud = sampleMesh(*s_mesh, {});
  ASSERT_TRUE(cloud.has_value());
  render::SnapshotRequest cloudRequest;
  cloudRequest.cloud = &*cloud;
  cloudRequest.width = 640;
  cloudRequest.height = 400;
  auto points = render::renderSnapshot(cloudRequest);
  ASSERT_TRUE(points.has_value());
  test::expectMatchesGolden(*points, "builtin_head_cloud_front.png", 96, 0.8);
}

TEST_F(BuiltinHead, FacePoseFromTheRgbdViewIsThePapersFrameOfItsEyes) {
  // Eyes from dlib's landmarks and the rendered depth (mm) against the paper's frame of the mesh's own eye
  // landmarks (the mean of the six 3D points around each eye).
  auto landmarker = FaceLandmarker::create();
  ASSERT_TRUE(landmarker.has_value());
  for (const double yaw : {0.0, 20.0}) {
    const Rendered r = renderFrontal(*s_mesh, 0.45, yaw);
    auto face = landmarker->detectPrimary(r.image);
    ASSERT_TRUE(face) << face.error().message;
    auto pose = estimateFacePose(face->face.landmarks, r.depth, r.K);
    ASSERT_TRUE(pose) << pose.error().message;
    const Pose T_C_H = r.T_H_C.inverse();
    Eigen::Vector3d er = Eigen::Vector3d::Zero(), el = Eigen::Vector3d::Zero();
    for (int i = 0; i < 6; ++i) {
      er += T_C_H * s_landmarks[36 + i] / 6;
      el += T_C_H * s_landmarks[42 + i] / 6;
    }
    auto truth = facePoseFromEyes(er, el);
    ASSERT_TRUE(truth);
    const double position = (pose->T_C_F.translation() - truth->translation()).norm();
    const double angle = Eigen::AngleAxisd(pose->T_C_F.linear().transpose() * truth->linear()).angle() * 180 / M_PI;
    std::printf("yaw %.0f: face origin %.2f mm, axes %.2f deg from the mesh's eyes; eyes %.1f mm apart\n", yaw,
                position * 1e3, angle, (pose->rightEye - pose->leftEye).norm() * 1e3);
    EXPECT_LT(position, 0.0025) << yaw;
    EXPECT_LT(angle, 1.5) << yaw;
  }
}
