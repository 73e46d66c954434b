// The per-view steps of the reconstruction: the face crop, RGB-D to a coloured cloud in the base frame,
// normals facing the viewpoints, statistical outlier removal, the 2 mm voxel grid; and the real Kinect
// cloud through crop, normals and outlier removal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <random>

#include "pipeline/cloud_filters.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/rgbd_cloud.hpp"

using namespace skinlaser;

namespace {

const CameraIntrinsics kK{160, 120, 150.0, 150.0, 80.0, 60.0};

Cloud sphereCap(double R, double capAngle, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Cloud c;
  c.hasColors = true;
  const double zMin = std::cos(capAngle);
  for (int i = 0; i < n; ++i) {
    const double z = zMin + (1 - zMin) * u(rng), phi = 2 * std::numbers::pi * u(rng);
    const double s = std::sqrt(1 - z * z);
    SurfacePoint p;
    p.x = (R * Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z)).cast<float>();
    p.c = {200, 150, 120};
    c.points.push_back(p);
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  return c;
}

}  // namespace

TEST(FaceCrop, TheBoxGrownByTheMarginAndClippedToTheImage) {
  auto r = faceCrop(FaceBox{100, 100, 199, 199}, 640, 480, {0.2, 0.6, 0.2});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->left, 80);
  EXPECT_EQ(r->top, 40);
  EXPECT_EQ(r->right, 219);
  EXPECT_EQ(r->bottom, 219);
  auto edge = faceCrop(FaceBox{600, 400, 699, 499}, 640, 480);
  ASSERT_TRUE(edge);
  EXPECT_EQ(edge->right, 639);
  EXPECT_EQ(edge->bottom, 479);
  EXPECT_FALSE(faceCrop(FaceBox{700, 500, 800, 600}, 640, 480));
  EXPECT_FALSE(faceCrop(FaceBox{std::nan(""), 0, 10, 10}, 640, 480));
  EXPECT_FALSE(faceCrop(FaceBox{0, 0, 10, 10}, 640, 480, {-1, 0.6, 0.2}));
}

TEST(RgbdToCloud, EveryValidPixelBackProjectedIntoTheBaseFrame) {
  Image8 color(kK.width, kK.height, 3);
  Image16 depth(kK.width, kK.height);
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      depth.at(u, v) = static_cast<std::uint16_t>(400 + u);  // a slanted plane, mm
      color.at(u, v)[0] = static_cast<std::uint8_t>(u);
      color.at(u, v)[1] = static_cast<std::uint8_t>(v);
    }
  }
  depth.at(50, 40) = 0;     // a hole
  depth.at(51, 40) = 3000;  // the wall behind
  const Pose T_B_C =
      makePose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(), {0.5, -0.1, 0.3});
  const PixelRect crop{40, 30, 99, 79};
  auto cloud = rgbdToCloud(color, depth, kK, T_B_C, crop);
  ASSERT_TRUE(cloud) << cloud.error().message;
  ASSERT_TRUE(cloud->isOrganized());
  EXPECT_EQ(cloud->width, 60u);
  EXPECT_EQ(cloud->height, 50u);
  EXPECT_EQ(countFinite(*cloud), 60u * 50u - 2u);
  for (int v = crop.top; v <= crop.bottom; ++v) {
    for (int u = crop.left; u <= crop.right; ++u) {
      const SurfacePoint& p = cloud->points[std::size_t(v - crop.top) * 60 + std::size_t(u - crop.left)];
      if ((u == 50 || u == 51) && v == 40) {
        EXPECT_FALSE(p.x.allFinite());
        continue;
      }
      const Eigen::Vector3d inC = T_B_C.inverse() * p.x.cast<double>();
      EXPECT_NEAR(inC.z(), (400 + u) * 1e-3, 1e-6);
      EXPECT_NEAR(kK.project(inC).x(), u + 0.5, 1e-3);
      EXPECT_NEAR(kK.project(inC).y(), v + 0.5, 1e-3);
      EXPECT_EQ(p.c[0], u);
      EXPECT_EQ(p.c[1], v);
    }
  }
  EXPECT_FALSE(rgbdToCloud(color, Image16(80, 60), kK, T_B_C, crop));
  EXPECT_FALSE(rgbdToCloud(color, depth, kK, T_B_C, PixelRect{10, 10, 5, 5}));
  Image16 far(kK.width, kK.height);
  std::fill(far.data.begin(), far.data.end(), 5000);
  auto none = rgbdToCloud(color, far, kK, T_B_C, crop);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::NotFound);
}

TEST(CloudFilters, NormalsOfASphereCapFaceTheViewpoint) {
  // A cheek-like cap (R = 70 mm) seen from outside; the normals are radial and point out, towards the
  // camera; seen from inside (the centre) they all flip.
  const Cloud cap = sphereCap(0.07, 0.6, 20000, 1);
  const std::vector<Eigen::Vector3d> outside{{0, 0, 0.5}}, inside{{0, 0, 0}};
  auto out = estimateNormals(cap, outside);
  ASSERT_TRUE(out) << out.error().message;
  ASSERT_GT(out->size(), 19000u);
  double worst = 0;
  for (const SurfacePoint& p : out->points) {
    const Eigen::Vector3f radial = p.x.normalized();
    EXPECT_NEAR(p.n.norm(), 1.0f, 1e-4f);
    worst = std::max(worst, std::acos(std::clamp(double(p.n.dot(radial)), -1.0, 1.0)));
  }
  EXPECT_LT(worst * 180 / std::numbers::pi, 8.0);
  auto in = estimateNormals(cap, inside);
  ASSERT_TRUE(in);
  for (const SurfacePoint& p : in->points) EXPECT_LT(p.n.dot(p.x.normalized()), 0.0f);
  EXPECT_FALSE(estimateNormals(cap, {}));
  EXPECT_FALSE(estimateNormals(Cloud{}, outside));
  Cloud nan = cap;
  for (SurfacePoint& p : nan.points) p.x.x() = std::nanf("");
  EXPECT_FALSE(estimateNormals(nan, outside));
}

TEST(CloudFilters, FloatingPointsAreRemovedAndTheSurfaceKept) {
  Cloud c = sphereCap(0.07, 0.6, 10000, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int i = 0; i < 60; ++i) {  // flying pixels 2-6 cm in front of the surface
    SurfacePoint p;
    p.x = Eigen::Vector3f(float(u(rng)), float(u(rng)), float(0.07 + 0.04 + 0.5 * u(rng)));
    c.points.push_back(p);
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  auto out = removeOutliers(c);
  ASSERT_TRUE(out) << out.error().message;
  std::size_t floating = 0;
  for (const SurfacePoint& p : out->points) {
    if (std::abs(p.x.norm() - 0.07f) > 0.005f) ++floating;
  }
  EXPECT_EQ(floating, 0u);
  EXPECT_GT(out->size(), 9700u);
  EXPECT_FALSE(removeOutliers(c, {0, 2.0}));
}

TEST(CloudFilters, VoxelGridAveragesEachTwoMillimetreVoxel) {
  // A 40 x 40 mm plane sampled every 0.5 mm: one point per 2 mm voxel, normals unit, colours averaged.
  Cloud c;
  c.hasNormals = c.hasColors = true;
  for (int i = 0; i < 80; ++i) {
    for (int j = 0; j < 80; ++j) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(0.00025f + 0.0005f * i, 0.00025f + 0.0005f * j, 0.001f);
      p.n = Eigen::Vector3f(0.1f * ((i + j) % 2 ? 1 : -1), 0, 1).normalized();
      p.c = {static_cast<std::uint8_t>((i % 4) * 10), 100, 200};
      c.points.push_back(p);
    }
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  auto out = voxelDownsample(c, 0.002);
  ASSERT_TRUE(out) << out.error().message;
  EXPECT_EQ(out->size(), 400u);
  for (const SurfacePoint& p : out->points) {
    EXPECT_NEAR(p.n.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(p.n.z(), 1.0f, 1e-5f);
    EXPECT_NEAR(p.c[0], 15, 1);
    EXPECT_EQ(p.c[2], 200);
  }
  EXPECT_FALSE(voxelDownsample(c, 0));
  EXPECT_FALSE(voxelDownsample(c, 1e-9));
}

TEST(CloudFilters, TheRealKinectCloudGoesThroughCropNormalsAndOutlierRemoval) {
  const std::string path = std::string(LASER_TEST_DATA) + "/rgbd/pcl_kinect_person/person.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  auto cloud = readCloud(path);
  ASSERT_TRUE(cloud) << cloud.error().message;
  // The head and shoulders: the middle of the 640 x 480 view.
  auto crop = cropOrganized(*cloud, PixelRect{160, 0, 479, 359});
  ASSERT_TRUE(crop) << crop.error().message;
  const std::vector<Eigen::Vector3d> kinect{Eigen::Vector3d::Zero()};
  auto normals = estimateNormals(*crop, kinect, {0.01, 5});
  ASSERT_TRUE(normals) << normals.error().message;
  auto clean = removeOutliers(*normals);
  ASSERT_TRUE(clean) << clean.error().message;
  auto voxels = voxelDownsample(*clean, 0.002);
  ASSERT_TRUE(voxels) << voxels.error().message;
  std::cout << "person.pcd: " << countFinite(*cloud) << " finite points, crop " << countFinite(*crop)
            << ", with normals " << normals->size() << ", after outlier removal " << clean->size() << ", 2 mm voxels "
            << voxels->size() << "\n";
  EXPECT_GT(clean->size(), 50000u);
  EXPECT_LT(clean->size(), normals->size());
  for (const SurfacePoint& p : voxels->points) {
    ASSERT_TRUE(p.x.allFinite() && p.n.allFinite());
    EXPECT_NEAR(p.n.norm(), 1.0f, 1e-3f);
    EXPECT_GT(p.n.dot(-p.x.normalized()), -0.05f);  // towards the sensor (or grazing)
  }
}

TEST(CloudFilters, VoxelPointsProjectedOntoTheLocalPlaneLoseTheNoise) {
  // A plane at z = 0 sampled every 0.7 mm (a camera pixel at 0.4 m) with 0.6 mm of depth noise: the 2 mm
  // voxel centroids keep much of it (the noise straddles voxel boundaries), the plane through all the points
  // around each removes most of the rest.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.0006);
  Cloud raw;
  raw.hasColors = true;
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 60; ++j) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(0.0007f * i, 0.0007f * j, float(noise(rng)));
      p.n = Eigen::Vector3f::UnitZ();
      raw.points.push_back(p);
    }
  }
  raw.width = static_cast<std::uint32_t>(raw.points.size());
  raw.hasNormals = true;
  auto rms = [](const Cloud& c, double margin) {
    double s = 0;
    std::size_t n = 0;
    for (const SurfacePoint& p : c.points) {
      if (p.x.x() < margin || p.x.y() < margin || p.x.x() > 0.0413 - margin || p.x.y() > 0.0413 - margin) continue;
      s += double(p.x.z()) * p.x.z();
      ++n;
    }
    return std::sqrt(s / double(n));
  };
  auto voxels = voxelDownsample(raw, 0.002);
  ASSERT_TRUE(voxels);
  auto projected = projectToLocalPlanes(*voxels, raw, 0.002);
  ASSERT_TRUE(projected) << projected.error().message;
  const double before = rms(*voxels, 0.003), after = rms(*projected, 0.003);
  std::cout << "noisy plane: voxel centroids " << before * 1e3 << " mm RMS, projected " << after * 1e3 << " mm\n";
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(after, 0.00025);
  std::size_t upright = 0;
  for (const SurfacePoint& p : projected->points) upright += p.n.z() > 0.9f ? 1 : 0;
  EXPECT_GT(double(upright), 0.9 * double(projected->size()));  // the plane's normal (noisy at the edges)
  EXPECT_FALSE(projectToLocalPlanes(*voxels, Cloud{}, 0.002));
  EXPECT_FALSE(projectToLocalPlanes(*voxels, raw, 0));
}
