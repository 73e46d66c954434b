// The seven regions: the table, polygon tests, and the segmentation of the built-in head sampled into a
// cloud, seen from a frontal camera at 0.4 m with its ground-truth 3D landmarks projected as the landmarks.
#include "pipeline/face_regions.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "pipeline/cloud_io.hpp"
#include "pipeline/mesh.hpp"

using namespace skinlaser;

namespace {

struct FrontalHead {
  Cloud cloud;
  std::array<Eigen::Vector3d, 68> landmarks3d;
  Landmarks2d landmarks;
  FrontalView view;
};

/// The head in its frame H (x to the viewer's right, y up, z out of the face), a camera 0.4 m in front.
const FrontalHead& head() {
  static const FrontalHead h = [] {
    FrontalHead out;
    auto mesh = loadMesh(std::string(LASER_ASSET_DIR) + "/builtin_head.glb");
    EXPECT_TRUE(mesh) << (mesh ? "" : mesh.error().message);
    MeshSamplingParams sp;
    sp.density = 8.0e5;  // about 100k points over the whole head
    auto cloud = sampleMesh(*mesh, sp);
    EXPECT_TRUE(cloud);
    out.cloud = std::move(*cloud);
    std::ifstream f(std::string(LASER_ASSET_DIR) + "/builtin_head_landmarks.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    Eigen::Matrix3d R;  // camera axes in H: x right, y down, z into the face
    R.col(0) = Eigen::Vector3d::UnitX();
    R.col(1) = -Eigen::Vector3d::UnitY();
    R.col(2) = -Eigen::Vector3d::UnitZ();
    out.view.T_W_C = makePose(R, {0.0, 0.0, 0.4});
    const Pose T_C_W = out.view.T_W_C.inverse();
    for (std::size_t i = 0; i < 68; ++i) {
      out.landmarks3d[i] = Eigen::Vector3d(j["landmarks"][i][0].get<double>(), j["landmarks"][i][1].get<double>(),
                                           j["landmarks"][i][2].get<double>());
      out.landmarks[i] = out.view.intrinsics.project(T_C_W * out.landmarks3d[i]);
    }
    return out;
  }();
  return h;
}

Eigen::Vector3d meanOf(const Cloud& c, const std::vector<FaceRegion>& labels, FaceRegion r) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == r) m += c.points[i].x.cast<double>(), ++n;
  }
  return n ? Eigen::Vector3d(m / n) : m;
}

}  // namespace

TEST(FaceRegions, TableHasSevenPolygonsOverLandmarkIndices) {
  const auto& table = faceRegionTable();
  for (std::size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(table[i].region, kFaceRegions[i]);
    EXPECT_GE(table[i].landmarks.size(), 8u);
    for (int k : table[i].landmarks) {
      EXPECT_GE(k, 0);
      EXPECT_LT(k, 68);
      EXPECT_FALSE(k >= 60) << "inner lip points are never region corners";
    }
    EXPECT_EQ(parseFaceRegion(toString(table[i].region)), table[i].region);
  }
  EXPECT_FALSE(parseFaceRegion("ear"));
}

TEST(FaceRegions, RayCastingHandlesConcavePolygons) {
  const std::vector<Eigen::Vector2d> u = {{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
  EXPECT_TRUE(insidePolygon(u, {0.5, 2.5}));
  EXPECT_TRUE(insidePolygon(u, {2.5, 2.5}));
  EXPECT_TRUE(insidePolygon(u, {1.5, 0.5}));
  EXPECT_FALSE(insidePolygon(u, {1.5, 2.0}));  // in the notch
  EXPECT_FALSE(insidePolygon(u, {4.0, 1.0}));
}

TEST(FaceRegions, BuiltinHeadSegmentsIntoSevenPlausibleRegions) {
  const FrontalHead& h = head();
  auto s = segmentFace(h.cloud.points, h.landmarks, h.view);
  ASSERT_TRUE(s) << s.error().message;
  for (FaceRegion r : kFaceRegions) {
    EXPECT_GT(s->counts[static_cast<std::size_t>(r)], 300u) << toString(r);
    EXPECT_FALSE(s->regionErrors[static_cast<std::size_t>(r)]) << toString(r);
  }
  const auto& L = h.landmarks3d;
  const auto mean = [&](FaceRegion r) { return meanOf(h.cloud, s->labels, r); };
  // The patient's left is the viewer's right (+x in H).
  EXPECT_GT(mean(FaceRegion::LeftCheek).x(), 0.02);
  EXPECT_LT(mean(FaceRegion::RightCheek).x(), -0.02);
  EXPECT_GT(mean(FaceRegion::LeftJaw).x(), 0.0);
  EXPECT_LT(mean(FaceRegion::RightJaw).x(), 0.0);
  EXPECT_GT(mean(FaceRegion::Forehead).y(), std::max(L[19].y(), L[24].y()));
  EXPECT_LT(mean(FaceRegion::LeftJaw).y(), L[54].y());
  EXPECT_LT(mean(FaceRegion::UpperLip).y(), L[33].y());
  EXPECT_GT(mean(FaceRegion::UpperLip).y(), L[51].y() - 0.002);
  EXPECT_GT(mean(FaceRegion::Nose).z(), mean(FaceRegion::LeftCheek).z() + 0.01);  // the nose stands out
  EXPECT_NEAR(mean(FaceRegion::Nose).x(), 0.0, 0.005);
  // For looking at: the cloud coloured by region (test-output/face_regions_builtin.ply).
  Cloud coloured = h.cloud;
  coloured.hasColors = true;
  const std::array<Rgb, 8> colours = {Rgb{200, 200, 200}, Rgb{230, 60, 60},  Rgb{240, 160, 40}, Rgb{60, 120, 230},
                                      Rgb{60, 200, 220},  Rgb{120, 200, 60}, Rgb{200, 80, 200}, Rgb{250, 230, 60}};
  for (std::size_t i = 0; i < coloured.points.size(); ++i) {
    coloured.points[i].c = colours[static_cast<std::size_t>(s->labels[i])];
  }
  EXPECT_TRUE(writeCloud(std::string(LASER_TEST_OUT) + "/face_regions_builtin.ply", coloured));
  // Nothing behind the face surface is labelled: the back of the head, under the chin.
  EXPECT_GT(s->hidden, h.cloud.points.size() / 3);
  for (std::size_t i = 0; i < s->labels.size(); ++i) {
    if (s->labels[i] != FaceRegion::None) {
      ASSERT_GT(h.cloud.points[i].x.z(), -0.06f) << "labelled point far behind the face";
      ASSERT_GT(h.cloud.points[i].n.z(), 0.0f) << "labelled point facing away from the camera";
    }
  }
}

TEST(FaceRegions, DegenerateLandmarksFailThatRegionOnly) {
  const FrontalHead& h = head();
  Landmarks2d collapsed = h.landmarks;
  for (int i : {27, 31, 32, 33, 34, 35, 39, 42}) collapsed[static_cast<std::size_t>(i)] = h.landmarks[30];
  auto s = segmentFace(h.cloud.points, collapsed, h.view);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_TRUE(s->regionErrors[static_cast<std::size_t>(FaceRegion::Nose)]);
  EXPECT_EQ(s->counts[static_cast<std::size_t>(FaceRegion::Nose)], 0u);
  EXPECT_GT(s->counts[static_cast<std::size_t>(FaceRegion::Forehead)], 300u);

  Landmarks2d point{};
  EXPECT_FALSE(segmentFace(h.cloud.points, point, h.view)) << "every polygon degenerate";
  Landmarks2d nan = h.landmarks;
  nan[10].x() = std::nan("");
  EXPECT_FALSE(segmentFace(h.cloud.points, nan, h.view));
  EXPECT_FALSE(segmentFace({}, h.landmarks, h.view));
}

namespace {

/// The points of the built-in head's left cheek.
std::vector<SurfacePoint> leftCheek() {
  const FrontalHead& h = head();
  auto base = segmentFace(h.cloud.points, h.landmarks, h.view);
  EXPECT_TRUE(base) << (base ? "" : base.error().message);
  std::vector<SurfacePoint> out;
  for (std::size_t i = 0; base && i < h.cloud.size(); ++i) {
    if (base->labels[i] == FaceRegion::LeftCheek) out.push_back(h.cloud.points[i]);
  }
  return out;
}

/// The points with their normals turned about the vertical towards the side of the head, `deg` away from
/// the ray to the frontal camera (plus `noise(rng)` degrees each, when given).
std::vector<SurfacePoint> turnedFromTheView(std::vector<SurfacePoint> pts, double deg,
                                            const std::function<double()>& noise = {}) {
  const Eigen::Vector3d camera = head().view.T_W_C.translation();
  for (SurfacePoint& p : pts) {
    const Eigen::Vector3d ray = (camera - p.x.cast<double>()).normalized();
    const Eigen::Vector3d side = ray.cross(Eigen::Vector3d::UnitY()).normalized();
    const double a = (deg + (noise ? noise() : 0.0)) * std::numbers::pi / 180.0;
    p.n = (std::cos(a) * ray + std::sin(a) * side).cast<float>();
  }
  return pts;
}

}  // namespace

TEST(FaceRegions, SkinSeenEdgeOnIsNotLabelled) {
  // The cheeks' points, their normals turned about the vertical towards the side of the head: up to the
  // largest view angle (75 deg) they keep their label, beyond it the frontal view sees them edge-on.
  const FrontalHead& h = head();
  const std::vector<SurfacePoint> cheek = leftCheek();
  ASSERT_GT(cheek.size(), 200u);
  auto labelledAt = [&](double deg) {
    auto s = segmentFace(turnedFromTheView(cheek, deg), h.landmarks, h.view);
    EXPECT_TRUE(s);
    return s ? std::pair{s->counts[static_cast<std::size_t>(FaceRegion::LeftCheek)], s->edgeOn}
             : std::pair{std::size_t{0}, std::size_t{0}};
  };
  const auto [at70, edge70] = labelledAt(70);
  const auto [at80, edge80] = labelledAt(80);
  EXPECT_GT(at70, cheek.size() * 95 / 100);
  EXPECT_LT(edge70, cheek.size() / 20);
  EXPECT_EQ(at80, 0u);
  EXPECT_GT(edge80, cheek.size() * 95 / 100);
  SegmentationParams bad;
  bad.maxViewAngle = 0;
  EXPECT_FALSE(segmentFace(cheek, h.landmarks, h.view, bad));
}

TEST(FaceRegions, NoisyNormalsNearTheLargestViewAngleDoNotSpeckleTheLabels) {
  // A scan's normals scatter by a few degrees: where the skin turns near the largest view angle (75 deg),
  // judging each point by its own normal would leave a speckle of labelled and unlabelled points along the
  // face's sides that no shot fits in. The angle is judged by its mean over the skin around the point.
  const FrontalHead& h = head();
  const std::vector<SurfacePoint> cheek = leftCheek();
  ASSERT_GT(cheek.size(), 200u);
  // The normals turned by deg, each give or take 4 degrees (normal noise).
  auto labelled = [&](double deg, const SegmentationParams& params) {
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 4.0);
    auto s = segmentFace(turnedFromTheView(cheek, deg, [&] { return noise(rng); }), h.landmarks, h.view, params);
    EXPECT_TRUE(s);
    return s ? s->counts[static_cast<std::size_t>(FaceRegion::LeftCheek)] : std::size_t{0};
  };
  const SegmentationParams averaged;
  EXPECT_GT(labelled(72, averaged), cheek.size() * 97 / 100);
  EXPECT_LT(labelled(78, averaged), cheek.size() * 3 / 100);
  // Each point judged by its own normal: about a quarter of them on the wrong side of the limit.
  SegmentationParams own;
  own.viewAngleRadius = 0;
  EXPECT_LT(labelled(72, own), cheek.size() * 85 / 100);
  EXPECT_GT(labelled(78, own), cheek.size() * 15 / 100);
  for (const double bad : {-0.001, 1e-6, 0.2, std::nan("")}) {
    SegmentationParams p;
    p.viewAngleRadius = bad;
    EXPECT_FALSE(segmentFace(cheek, h.landmarks, h.view, p)) << bad;
  }
}

TEST(FaceRegions, AnIslandCutOffFromItsRegionLosesItsLabel) {
  // The left cheek with a patch of 20 of its points moved 60 mm back along the view (as a stray point on
  // the ear that falls inside the cheek's polygon): the patch is cut off from the cheek and loses its
  // label; with islands kept (smallestIsland 0) it keeps it.
  const FrontalHead& h = head();
  std::vector<SurfacePoint> cheek = leftCheek();
  ASSERT_GT(cheek.size(), 200u);
  // The patch: the 20 points of the cheek nearest its first point.
  std::vector<std::size_t> order(cheek.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const Eigen::Vector3f seed = cheek[0].x;
  std::partial_sort(order.begin(), order.begin() + 20, order.end(), [&](std::size_t a, std::size_t b) {
    return (cheek[a].x - seed).squaredNorm() < (cheek[b].x - seed).squaredNorm();
  });
  const Eigen::Vector3f back = (seed - h.view.T_W_C.translation().cast<float>()).normalized() * 0.06f;
  std::vector<std::uint8_t> moved(cheek.size(), 0);
  for (std::size_t k = 0; k < 20; ++k) moved[order[k]] = 1;
  std::vector<SurfacePoint> rest, patch;
  for (std::size_t i = 0; i < cheek.size(); ++i) {
    if (moved[i]) {
      SurfacePoint p = cheek[i];
      p.x += back;
      patch.push_back(p);
    } else {
      rest.push_back(cheek[i]);
    }
  }
  std::vector<SurfacePoint> pts = rest;
  pts.insert(pts.end(), patch.begin(), patch.end());
  auto labelledPatch = [&](const SegmentationResult& r) {
    std::size_t n = 0;
    for (std::size_t i = rest.size(); i < pts.size(); ++i) n += r.labels[i] == FaceRegion::LeftCheek;
    return n;
  };
  // Kept, the patch is labelled where the cheek's points do not hide it (those sharing its z-buffer cells).
  SegmentationParams keep;
  keep.smallestIsland = 0;
  auto kept = segmentFace(pts, h.landmarks, h.view, keep);
  ASSERT_TRUE(kept) << kept.error().message;
  const std::size_t seen = labelledPatch(*kept);
  EXPECT_GE(seen, 10u);
  EXPECT_EQ(kept->islands, 0u);
  auto s = segmentFace(pts, h.landmarks, h.view);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(labelledPatch(*s), 0u);
  EXPECT_EQ(s->islands, seen);
  const auto cheekIndex = static_cast<std::size_t>(FaceRegion::LeftCheek);
  EXPECT_EQ(s->counts[cheekIndex], kept->counts[cheekIndex] - seen);
  SegmentationParams bad;
  bad.smallestIsland = 2;
  EXPECT_FALSE(segmentFace(pts, h.landmarks, h.view, bad));
  bad.smallestIsland = 0.1;
  bad.islandCube = 0;
  EXPECT_FALSE(segmentFace(pts, h.landmarks, h.view, bad));
}
