// Snapshots compared to golden PNGs (tests/golden/): a synthetic coloured sphere cloud and the Lee
// Perry-Smith head scan. Regenerate with LASER_UPDATE_GOLDEN=1, then look at every PNG.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "golden.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/safety_zone.hpp"
#include "pipeline/tool_pose.hpp"
#include "render/camera.hpp"
#include "render/image_compare.hpp"
#include "render/plan_markers.hpp"
#include "render/region_colours.hpp"
#include "render/snapshot.hpp"

namespace skinlaser::render {
namespace {

// Golden thresholds: llvmpipe is deterministic on one machine; the margin absorbs other CPUs' rounding
// along silhouettes while still catching any change of shape, shading or orientation.
constexpr int kMaxThreshold = 96;
constexpr double kMeanThreshold = 0.5;

// Fibonacci sphere (radius 0.1 m around (0.02, -0.01, 0.5)), coloured by its normal, with a red cap
// at the top (+y) and a blue marker patch on +x so that orientation mistakes show.
Cloud sphereCloud(int count) {
  Cloud cloud;
  cloud.hasNormals = true;
  cloud.hasColors = true;
  // The golden angle in double: in float, golden * i loses the lattice for large i.
  const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
  const Eigen::Vector3f centre(0.02f, -0.01f, 0.5f);
  for (int i = 0; i < count; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / count;
    const double r = std::sqrt(1.0 - y * y);
    const Eigen::Vector3f n = Eigen::Vector3d(r * std::cos(golden * i), y, r * std::sin(golden * i)).cast<float>();
    SurfacePoint p;
    p.x = centre + 0.1f * n;
    p.n = n;
    const Eigen::Vector3f c = 0.5f * (n + Eigen::Vector3f::Ones()) * 255.0f;
    p.c = {std::uint8_t(c.x()), std::uint8_t(c.y()), std::uint8_t(c.z())};
    if (n.y() > 0.9f) p.c = {230, 30, 30};
    if (n.x() > 0.85f) p.c = {30, 30, 230};
    cloud.points.push_back(p);
  }
  cloud.width = std::uint32_t(cloud.points.size());
  return cloud;
}

const std::string kLeePerrySmithDir = std::string(LASER_TEST_DATA) + "/head/leeperrysmith";
const std::string kLeePerrySmith = kLeePerrySmithDir + "/LeePerrySmith.glb";

// The GLB does not reference its colour map, and its UVs are stored with v = 0 at the bottom.
Expected<TriangleMesh> loadTexturedLeePerrySmith() {
  MeshLoadOptions options;
  options.texturePath = kLeePerrySmithDir + "/Map-COL.jpg";
  options.flipV = true;
  return loadMesh(kLeePerrySmith, options);
}

TEST(Snapshot, SphereCloudMatchesGolden) {
  const Cloud cloud = sphereCloud(100000);
  SnapshotRequest request;
  request.cloud = &cloud;
  request.width = 640;
  request.height = 400;
  request.yawDeg = 30.0f;
  request.pitchDeg = 20.0f;
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->channels, 3);
  test::expectMatchesGolden(*image, "sphere_cloud.png", kMaxThreshold, kMeanThreshold);
}

// The console's and `skinlaser snapshot --regions --plan`'s view: the sphere's front cap split into two
// regions (left: nose, right: upper lip, the rest unlabelled), a hexagonal plan over it (4 mm shots, a row
// per 3.5 mm) with its first five shots visited, one unreachable, the tool at shot 7, seen through a
// camera pose (model matrix) as a scan's frontal camera would show it, fitted to the plan.
TEST(Snapshot, RegionsAndPlanPreviewMatchGolden) {
  Cloud cloud = sphereCloud(60000);
  const Eigen::Vector3f centre(0.02f, -0.01f, 0.5f);
  std::vector<FaceRegion> labels;
  for (const SurfacePoint& p : cloud.points) {
    const Eigen::Vector3f n = (p.x - centre).normalized();
    labels.push_back(n.z() < 0.8f ? FaceRegion::None : n.x() < 0 ? FaceRegion::Nose : FaceRegion::UpperLip);
  }
  std::array<bool, 8> selected{};
  selected[static_cast<std::size_t>(FaceRegion::Nose)] = true;  // the upper lip shows unselected
  colourByRegion(cloud, labels, selected);

  ShotPlan plan;
  std::size_t index = 0;
  for (FaceRegion region : {FaceRegion::Nose, FaceRegion::UpperLip}) {
    RegionPlan r;
    r.region = region;
    for (int row = -4; row <= 4; ++row) {
      for (int k = 0; k < 5; ++k) {
        const double x = (region == FaceRegion::Nose ? -0.022 : 0.004) + 0.004 * k + (row % 2 ? 0.002 : 0.0);
        const double y = 0.0035 * row;
        const Eigen::Vector3d n = Eigen::Vector3d(x, y, std::sqrt(0.01 - x * x - y * y)).normalized();
        PlannedShot shot;
        shot.position = centre.cast<double>() + 0.1 * n;
        shot.normal = n;
        if (index++ != 12) shot.joints = Joints{};
        r.shots.push_back(shot);
      }
    }
    plan.regions.push_back(r);
  }
  const TriangleMesh overlay = planPreviewMesh(plan, 0.004, 5, 7, kSnapshotMarkerLift);

  SnapshotRequest request;
  request.cloud = &cloud;
  request.overlay = &overlay;
  request.fitBox = planBounds(plan, 0.01f);
  // A camera 0.4 m in front of the sphere looking at it (OpenCV frame: z forward, y down), turned 15 degrees.
  const Eigen::Matrix3d R_W_C =
      Eigen::AngleAxisd(3.14159265358979 + 0.26, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d eye = centre.cast<double>() + R_W_C * Eigen::Vector3d(0, 0, -0.4);
  request.model = viewFromPose(makePose(R_W_C, eye));
  request.width = 640;
  request.height = 400;
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  test::expectMatchesGolden(*image, "regions_and_plan_preview.png", kMaxThreshold, kMeanThreshold);
}

// The Clean step's view: the sphere as captured, the points a pending polygon would delete (a cap of 35
// degrees around the view's lower left) highlighted.
TEST(Snapshot, CleanViewHighlightsThePendingDeletionMatchGolden) {
  const Cloud cloud = sphereCloud(60000);
  const Eigen::Vector3f centre(0.02f, -0.01f, 0.5f);
  const Eigen::Vector3f towards = Eigen::Vector3f(-0.5f, -0.5f, 1.0f).normalized();
  std::vector<std::uint8_t> pending;
  std::size_t flagged = 0;
  for (const SurfacePoint& p : cloud.points) {
    const bool inside = (p.x - centre).normalized().dot(towards) > std::cos(35.0f * 3.14159265f / 180.0f);
    pending.push_back(inside ? 1 : 0);
    flagged += inside ? 1 : 0;
  }
  ASSERT_GT(flagged, 3000u);
  SnapshotRequest request;
  request.cloud = &cloud;
  request.highlight = pending;
  request.width = 640;
  request.height = 400;
  request.yawDeg = -20.0f;
  request.pitchDeg = -15.0f;
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  test::expectMatchesGolden(*image, "clean_pending_highlight.png", kMaxThreshold, kMeanThreshold);
  // Too few flags for the cloud: refused with a reason, not drawn wrong.
  pending.resize(10);
  request.highlight = pending;
  auto refused = renderSnapshot(request);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("highlight"), std::string::npos) << refused.error().message;
}

// The Treat step's view: a row of shots over the sphere, the first three visited, the tool at the fifth
// with its three TOF rays (cast on the cloud from the flange pose of that shot) in the colour of their
// zone: on a 0.1 m sphere the sensors 35 mm off the beam read about 131 mm, the operation zone.
TEST(Snapshot, TreatViewShowsTheToolAndItsTofRaysMatchGolden) {
  const Cloud cloud = sphereCloud(60000);
  const Eigen::Vector3d centre(0.02, -0.01, 0.5);
  ShotPlan plan;
  RegionPlan r;
  r.region = FaceRegion::Nose;
  ToolPoseParams poseParams;
  poseParams.T_E_L = EndEffectorConfig{}.T_E_L;
  for (int k = -4; k <= 4; ++k) {
    const double a = 0.04 * k;
    const Eigen::Vector3d n(std::sin(a), 0.0, -std::cos(a));  // the sphere's side facing the camera (-z)
    PlannedShot shot;
    shot.position = centre + 0.1 * n;
    shot.normal = n;
    auto pose = toolPoseForShot(shot.position, shot.normal, poseParams);
    ASSERT_TRUE(pose) << pose.error().message;
    shot.pose = *pose;
    shot.joints = Joints{};
    r.shots.push_back(shot);
  }
  plan.regions.push_back(r);
  const std::size_t toolAt = 4;
  TriangleMesh overlay = planPreviewMesh(plan, 0.004, 3, toolAt, kSnapshotMarkerLift);
  const auto rays = castTofRays(plan.regions[0].shots[toolAt].pose.T_B_E, EndEffectorConfig{}.tof, cloud.points);
  const SafetyConfig safety;
  std::vector<double> readings;
  for (const TofRay& ray : rays) {
    EXPECT_NEAR(ray.reading, 0.131, 0.003);
    readings.push_back(ray.reading);
  }
  EXPECT_EQ(classifyZone(readings, safety), SafetyZone::Operation);
  appendTofRays(overlay, rays, safety);

  SnapshotRequest request;
  request.cloud = &cloud;
  request.overlay = &overlay;
  Eigen::AlignedBox3f box = planBounds(plan, 0.01f);
  for (const TofRay& ray : rays) box.extend(ray.origin.cast<float>());
  request.fitBox = box;
  // Seen from the side (70 degrees off the beam) so that the rays show their length.
  const Eigen::Matrix3d R_W_C = Eigen::AngleAxisd(1.22, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d eye = centre + R_W_C * Eigen::Vector3d(0, 0, -0.5);
  request.model = viewFromPose(makePose(R_W_C, eye));
  request.width = 640;
  request.height = 400;
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  test::expectMatchesGolden(*image, "treat_tool_tof_rays.png", kMaxThreshold, kMeanThreshold);
}

// The moving view's level of detail: an eighth of the points with wider splats still closes the surface
// (the same pixels covered, within 3 %) and looks alike (mean difference small), while drawing fewer points.
TEST(Snapshot, LevelOfDetailKeepsTheSurfaceClosed) {
  const Cloud cloud = sphereCloud(200000);
  SnapshotRequest request;
  request.cloud = &cloud;
  request.width = 640;
  request.height = 400;
  request.pointSizePx = 3.0f;
  request.background = {0, 0, 0};
  auto full = renderSnapshot(request);
  ASSERT_TRUE(full) << full.error().message;
  request.maxPoints = 25000;
  auto coarse = renderSnapshot(request);
  ASSERT_TRUE(coarse) << coarse.error().message;
  auto covered = [](const Image8& image) {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 2 < image.data.size(); i += 3)
      n += image.data[i] + image.data[i + 1] + image.data[i + 2] > 0;
    return n;
  };
  const double a = static_cast<double>(covered(*full)), b = static_cast<double>(covered(*coarse));
  EXPECT_GT(a, 50000.0);
  EXPECT_NEAR(b / a, 1.0, 0.03);
  auto diff = compareImages(*full, *coarse);
  ASSERT_TRUE(diff) << diff.error().message;
  EXPECT_LT(diff->meanAbsDiff, 12.0);
  EXPECT_GT(diff->differingPixels, 0u);  // it did draw differently (fewer, wider points)
}

TEST(Snapshot, TexturedLeePerrySmithFrontMatchesGolden) {
  auto mesh = loadTexturedLeePerrySmith();
  ASSERT_TRUE(mesh) << mesh.error().message;
  ASSERT_TRUE(mesh->hasTexture());
  SnapshotRequest request;
  request.mesh = &*mesh;
  request.width = 640;
  request.height = 400;
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  test::expectMatchesGolden(*image, "lee_perry_smith_front.png", kMaxThreshold, kMeanThreshold);
}

// Untextured: the Lambert shading of the real geometry on a white background.
TEST(Snapshot, LeePerrySmithThreeQuarterMatchesGolden) {
  auto mesh = loadMesh(kLeePerrySmith);
  ASSERT_TRUE(mesh) << mesh.error().message;
  SnapshotRequest request;
  request.mesh = &*mesh;
  request.width = 400;
  request.height = 400;
  request.yawDeg = 45.0f;
  request.pitchDeg = 15.0f;
  request.background = {255, 255, 255};
  auto image = renderSnapshot(request);
  ASSERT_TRUE(image) << image.error().message;
  test::expectMatchesGolden(*image, "lee_perry_smith_yaw45_pitch15.png", kMaxThreshold, kMeanThreshold);
}

TEST(Snapshot, IsDeterministic) {
  const Cloud cloud = sphereCloud(20000);
  SnapshotRequest request;
  request.cloud = &cloud;
  request.width = 320;
  request.height = 200;
  auto first = renderSnapshot(request);
  auto second = renderSnapshot(request);
  ASSERT_TRUE(first && second);
  auto comparison = compareImages(*first, *second);
  ASSERT_TRUE(comparison);
  EXPECT_EQ(comparison->maxAbsDiff, 0);
}

TEST(Snapshot, RejectsBadRequests) {
  const Cloud cloud = sphereCloud(10);
  TriangleMesh mesh;
  SnapshotRequest request;
  EXPECT_FALSE(renderSnapshot(request));  // neither
  request.cloud = &cloud;
  request.mesh = &mesh;
  EXPECT_FALSE(renderSnapshot(request));  // both
  request.mesh = nullptr;
  request.width = 0;
  EXPECT_FALSE(renderSnapshot(request));
  const Cloud empty;
  request.width = 64;
  request.cloud = &empty;
  auto result = renderSnapshot(request);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::Degenerate);
}

// Timing at the default 1280x800 (recorded, not asserted): context, upload, draw and readback.
TEST(Snapshot, RenderTimesAtDefaultSize) {
  const Cloud cloud = sphereCloud(100000);
  auto mesh = loadTexturedLeePerrySmith();
  ASSERT_TRUE(mesh) << mesh.error().message;
  auto time = [](const SnapshotRequest& request) {
    const auto start = std::chrono::steady_clock::now();
    auto image = renderSnapshot(request);
    EXPECT_TRUE(image);
    EXPECT_EQ(image->width, 1280);
    EXPECT_EQ(image->height, 800);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  SnapshotRequest cloudRequest;
  cloudRequest.cloud = &cloud;
  SnapshotRequest meshRequest;
  meshRequest.mesh = &*mesh;
  time(cloudRequest);  // warm-up (driver load, shader cache)
  const double cloudMs = time(cloudRequest);
  const double meshMs = time(meshRequest);
  RecordProperty("cloud_100k_ms", std::to_string(cloudMs));
  RecordProperty("lee_perry_smith_ms", std::to_string(meshMs));
  std::printf("[ timing ] 1280x800 snapshot: 100k-point cloud %.1f ms, Lee Perry-Smith mesh %.1f ms\n", cloudMs,
              meshMs);
}

}  // namespace
}  // namespace skinlaser::render
