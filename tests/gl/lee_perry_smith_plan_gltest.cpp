// The Lee Perry-Smith head scan (real third-party data), seated where the cell seats the patient: dlib
// finds the 68 landmarks on a frontal render, the sampled cloud is segmented into the seven regions and
// all seven are planned together, hex against the paper's s-path. Skipped when the shared data is absent.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/plan_json.hpp"
#include "pipeline/shot_plan.hpp"
#include "pipeline/shot_zones.hpp"
#include "plan_checks.hpp"
#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/offscreen_target.hpp"
#include "render/render_context.hpp"

using namespace skinlaser;

namespace {

const std::string kDir = std::string(LASER_TEST_DATA) + "/head/leeperrysmith";

}  // namespace

TEST(LeePerrySmith, SegmentedFromADlibFrontalViewAndPlannedJointly) {
  if (!std::filesystem::exists(kDir + "/LeePerrySmith.glb")) GTEST_SKIP() << "no " << kDir;
  auto mesh = loadMesh(kDir + "/LeePerrySmith.glb", {.texturePath = kDir + "/Map-COL.jpg", .flipV = true});
  ASSERT_TRUE(mesh) << mesh.error().message;
  transformMesh(*mesh, 0.042, Eigen::Matrix3d::Identity(), -0.042 * Eigen::Vector3d(-0.09, 1.10, 2.59));

  // Frontal render, 640x480, 0.45 m in front of the face (camera x right, y down, z towards the face).
  auto ctx = render::createHeadlessContext();
  ASSERT_TRUE(ctx) << ctx.error().message;
  const CameraIntrinsics K;
  const Pose T_H_C = makePose(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), {0.0, 0.0, 0.45});
  auto target = render::OffscreenTarget::create(K.width, K.height, 4);
  ASSERT_TRUE(target);
  auto drawable = render::MeshDrawable::create(*mesh);
  ASSERT_TRUE(drawable);
  target->clear({0.35f, 0.37f, 0.40f, 1.0f});
  const render::ViewParams view{render::viewFromPose(T_H_C), render::projectionFromIntrinsics(K, 0.05f, 3.0f), K.width,
                                K.height};
  ASSERT_TRUE(drawable->draw(view));
  auto rgba = target->readColor();
  ASSERT_TRUE(rgba);
  Image8 image(rgba->width, rgba->height, 3);
  for (std::size_t i = 0, n = std::size_t(rgba->width) * rgba->height; i < n; ++i) {
    for (int c = 0; c < 3; ++c) image.data[i * 3 + c] = rgba->data[i * 4 + c];
  }
  auto landmarker = FaceLandmarker::create();
  ASSERT_TRUE(landmarker) << landmarker.error().message;
  auto face = landmarker->detectPrimary(image);
  ASSERT_TRUE(face) << face.error().message;

  // The cloud, seated at T_B_H, and the frontal view in B.
  const CellConfig config = defaultCellConfig();
  const Pose& T_B_H = config.sim.T_B_H;
  // The mesh sampled at a density (points per m^2), seated.
  auto seatedSampling = [&](const MeshSamplingParams& sampling) {
    std::vector<SurfacePoint> out;
    auto cloud = sampleMesh(*mesh, sampling);
    if (!cloud) return out;
    for (SurfacePoint p : cloud->points) {
      p.x = (T_B_H * p.x.cast<double>()).cast<float>();
      p.n = (T_B_H.linear() * p.n.cast<double>()).cast<float>();
      out.push_back(p);
    }
    return out;
  };
  MeshSamplingParams sp;
  sp.density = 1.2e6;
  const std::vector<SurfacePoint> points = seatedSampling(sp);
  ASSERT_FALSE(points.empty());
  FrontalView frontal;
  frontal.intrinsics = K;
  frontal.T_W_C = T_B_H * T_H_C;
  auto segmented = segmentFace(points, face->face.landmarks, frontal);
  ASSERT_TRUE(segmented) << segmented.error().message;

  // Every region non-empty and where it belongs: forehead above the nose above the upper lip, the
  // patient's left cheek on the head's +x side (the image's right), jaws below the cheeks.
  std::array<Eigen::Vector3d, 9> centre;
  centre.fill(Eigen::Vector3d::Zero());  // Eigen's default constructor leaves a vector uninitialised
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto r = static_cast<std::size_t>(segmented->labels[i]);
    if (r != 0) centre[r] += (T_B_H.inverse() * points[i].x.cast<double>()) / double(segmented->counts[r]);
  }
  for (FaceRegion r : kFaceRegions) {
    EXPECT_GT(segmented->counts[static_cast<std::size_t>(r)], 500u) << toString(r);
    EXPECT_FALSE(segmented->regionErrors[static_cast<std::size_t>(r)]) << toString(r);
  }
  auto c = [&](FaceRegion r) { return centre[static_cast<std::size_t>(r)]; };
  EXPECT_GT(c(FaceRegion::Forehead).y(), c(FaceRegion::Nose).y() + 0.03);
  EXPECT_GT(c(FaceRegion::Nose).y(), c(FaceRegion::UpperLip).y());
  EXPECT_GT(c(FaceRegion::LeftCheek).x(), 0.02);
  EXPECT_LT(c(FaceRegion::RightCheek).x(), -0.02);
  EXPECT_LT(c(FaceRegion::LeftJaw).y(), c(FaceRegion::LeftCheek).y());
  EXPECT_LT(c(FaceRegion::RightJaw).y(), c(FaceRegion::RightCheek).y());

  ShotPlanParams params;
  params.tool.T_E_L = config.endEffector.T_E_L;
  params.pointArea = 1.0 / sp.density;
  auto hex = planShots(points, segmented->labels, kFaceRegions, params);
  params.layout.pattern = ShotPattern::SPath;
  auto square = planShots(points, segmented->labels, kFaceRegions, params);
  ASSERT_TRUE(hex && square);
  for (std::size_t i = 0; i < 7; ++i) {
    const RegionPlan& h = hex->regions[i];
    const RegionPlan& s = square->regions[i];
    ASSERT_FALSE(h.error) << h.name << ": " << h.error->message;
    // Every shot reachable (a site where the region's raster bridges a gap in the sampled skin, whose
    // surface there turns sideways out of the arm's reach, gets no shot).
    EXPECT_EQ(h.unreachable, 0u) << h.name;
    EXPECT_LT(h.coverage.overlapFraction, 1e-4) << h.name;
    // The hexagonal layout covers at least 1.12 times what the paper's does: measured 1.123 on the forehead
    // (410 shots against 365), 1.155 to 1.253 elsewhere.
    EXPECT_GE(h.coverage.coveredFraction, 1.12 * s.coverage.coveredFraction) << h.name;
    std::cout << "Lee Perry-Smith " << h.name << ": hex " << h.shots.size() << " shots Phi "
              << h.coverage.coveredFraction << " | s-path " << s.shots.size() << " Phi " << s.coverage.coveredFraction
              << " | " << h.tilted << " tilted, " << h.unreachable << " unreachable | area " << h.coverage.area * 1e4
              << " cm2, largest gap " << h.coverage.largestGap * 1e3 << " mm\n";
  }
  // The same ratios measured on the surface: another sampling of the mesh, 6.7 times denser, that the
  // planner never saw, segmented the same way. The disks are the same and lie inside their regions, so each
  // ratio is about the regions' shot counts' whatever the sampling: the forehead's 1.1228 to 1.1230 on four
  // such samplings, against 1.1234 on the planning points.
  MeshSamplingParams surface;
  surface.density = 8e6;
  surface.seed = 7;
  const std::vector<SurfacePoint> surfacePoints = seatedSampling(surface);
  ASSERT_FALSE(surfacePoints.empty());
  auto surfaceLabels = segmentFace(surfacePoints, face->face.landmarks, frontal);
  ASSERT_TRUE(surfaceLabels) << surfaceLabels.error().message;
  const double spot = params.layout.spotDiameter;
  const std::vector<double> hexOnSurface =
      test::coverageOnSampling(surfacePoints, surfaceLabels->labels, 1.0 / surface.density, *hex, spot);
  const std::vector<double> squareOnSurface =
      test::coverageOnSampling(surfacePoints, surfaceLabels->labels, 1.0 / surface.density, *square, spot);
  for (std::size_t i = 0; i < 7; ++i) {
    const FaceRegion r = hex->regions[i].region;
    const double h = hexOnSurface[i], s = squareOnSurface[i];
    // Measured 1.123 on the forehead, 1.148 to 1.237 elsewhere.
    EXPECT_GE(h, 1.12 * s) << toString(r);
    std::cout << "Lee Perry-Smith " << toString(r) << " on the surface: hex Phi " << h << " | s-path Phi " << s
              << " | ratio " << h / s << "\n";
  }
  std::cout << "Lee Perry-Smith all seven: hex Phi " << hex->coverage.coveredFraction << ", s-path Phi "
            << square->coverage.coveredFraction << "\n";
  EXPECT_LT(hex->coverage.overlapFraction, 1e-4);
  EXPECT_GT(hex->coverage.coveredFraction, 1.12 * square->coverage.coveredFraction);
  EXPECT_GE(hex->coverage.coveredFraction, 0.75);  // measured 0.768
  // Every disk inside its region: no sampled point of another region or of untreated skin on it.
  EXPECT_EQ(test::shotsCoveringOtherSkin(points, segmented->labels, *hex, 0.5 * params.layout.spotDiameter), 0u);

  // The TOF sensors over the head at each shot: turned about the beam where the paper's roll would leave
  // them outside the operation zone (the laser would not fire there).
  ShotPlan paperRoll = *hex;
  annotateShotZones(paperRoll, points, config.endEffector.tof, config.safety);
  rollShotsIntoOperationZone(*hex, points, config.endEffector.tof, config.safety);
  for (std::size_t i = 0; i < 7; ++i) {
    const RegionPlan& h = hex->regions[i];
    std::cout << "Lee Perry-Smith " << h.name << ": outside the TOF operation zone " << h.outsideOperationZone << " of "
              << h.shots.size() << " (paper's roll: " << paperRoll.regions[i].outsideOperationZone << "), turned "
              << h.rolled << "\n";
    EXPECT_EQ(h.unreachable, 0u) << h.name;
    EXPECT_LE(h.outsideOperationZone, paperRoll.regions[i].outsideOperationZone) << h.name;
  }
  const std::size_t outside = shotsOutsideOperationZone(*hex), outsidePaper = shotsOutsideOperationZone(paperRoll);
  std::cout << "Lee Perry-Smith all seven: outside the TOF operation zone " << outside << " of "
            << shotCount(*hex, false) << " (paper's roll: " << outsidePaper << ")\n";
  EXPECT_LT(outside, outsidePaper);

  // For a look: the cloud in the head's frame, grey outside the regions, a colour per region.
  const std::array<Rgb, 8> colours = {Rgb{120, 120, 120}, Rgb{230, 80, 80},  Rgb{240, 160, 60},  Rgb{80, 160, 230},
                                      Rgb{90, 200, 200},  Rgb{120, 200, 90}, Rgb{200, 110, 220}, Rgb{240, 220, 80}};
  Cloud dump;
  dump.hasColors = dump.hasNormals = true;
  const Pose T_H_B = T_B_H.inverse();
  for (std::size_t i = 0; i < points.size(); ++i) {
    SurfacePoint p = points[i];
    p.x = (T_H_B * p.x.cast<double>()).cast<float>();
    p.n = (T_H_B.linear() * p.n.cast<double>()).cast<float>();
    p.c = colours[static_cast<std::size_t>(segmented->labels[i])];
    dump.points.push_back(p);
  }
  EXPECT_TRUE(writeCloud((std::filesystem::path(LASER_TEST_OUT) / "lee_perry_smith_regions.ply").string(), dump));
  // And the hex plan's shots in the head's frame, for a look (`skinlaser snapshot --cloud
  // test-output/lee_perry_smith_regions.ply --plan test-output/lee_perry_smith_plan.json`; poses stay in B).
  ShotPlan inHead = *hex;
  for (RegionPlan& r : inHead.regions) {
    for (PlannedShot& s : r.shots) {
      s.position = T_H_B * s.position;
      s.normal = T_H_B.linear() * s.normal;
    }
  }
  EXPECT_TRUE(
      writePlanJson((std::filesystem::path(LASER_TEST_OUT) / "lee_perry_smith_plan.json").string(), inHead, {}));
  // The labelled cloud in B, as the plan saw it.
  Cloud segments;
  segments.hasColors = segments.hasNormals = true;
  segments.points = points;
  for (const FaceRegion label : segmented->labels) segments.labels.push_back(static_cast<std::int32_t>(label));
  EXPECT_TRUE(writeCloud((std::filesystem::path(LASER_TEST_OUT) / "lee_perry_smith_segments.ply").string(), segments));
}
