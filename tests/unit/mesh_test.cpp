#include "pipeline/mesh.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace skinlaser;

namespace {
TriangleMesh unitSquare() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.texture = Image8(2, 2, 3);
  // left column red, right column blue
  for (int y = 0; y < 2; ++y) {
    m.texture.at(0, y)[0] = 255;
    m.texture.at(1, y)[2] = 255;
  }
  computeVertexNormals(m);
  return m;
}
}  // namespace

TEST(Mesh, NormalsAndArea) {
  TriangleMesh m = unitSquare();
  ASSERT_TRUE(m.hasNormals());
  for (const auto& n : m.normals) EXPECT_NEAR((n - Eigen::Vector3f(0, 0, 1)).norm(), 0, 1e-6);
  EXPECT_NEAR(surfaceArea(m), 1.0, 1e-9);
  transformMesh(m, 0.5, Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(), {1, 2, 3});
  EXPECT_NEAR(surfaceArea(m), 0.25, 1e-6);
  EXPECT_NEAR((m.normals[0] - Eigen::Vector3f(0, -1, 0)).norm(), 0, 1e-6);
}

TEST(Mesh, SamplingDensityNormalsAndTexture) {
  const TriangleMesh m = unitSquare();
  auto cloud = sampleMesh(m, {10000.0, 3});
  ASSERT_TRUE(cloud.has_value());
  EXPECT_EQ(cloud->size(), 10000u);
  int redLeft = 0, left = 0;
  for (const auto& p : cloud->points) {
    EXPECT_GE(p.x.x(), -1e-6);
    EXPECT_LE(p.x.x(), 1 + 1e-6);
    EXPECT_NEAR(p.n.z(), 1.0, 1e-6);
    if (p.x.x() < 0.2) {
      ++left;
      redLeft += p.c[0] > 200 && p.c[2] < 60;
    }
  }
  // Uniform over the area: ~20 % of the points have x < 0.2 (binomial sd ~0.4 %).
  EXPECT_NEAR(left / 10000.0, 0.2, 0.015);
  EXPECT_GT(redLeft, left * 0.95);
  EXPECT_FALSE(sampleMesh(m, {-1.0, 1}).has_value());
  EXPECT_FALSE(sampleMesh(TriangleMesh{}, {100.0, 1}).has_value());
}

TEST(Mesh, GlbRoundTripThroughAssimp) {
  const TriangleMesh m = unitSquare();
  const std::string path = std::string(LASER_TEST_OUT) + "/square.glb";
  ASSERT_TRUE(writeGlb(path, m).has_value());
  auto back = loadMesh(path);
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(back->vertices.size(), 4u);
  EXPECT_EQ(back->triangles.size(), 2u);
  ASSERT_TRUE(back->hasUvs());
  ASSERT_TRUE(back->hasTexture());
  EXPECT_EQ(back->texture.width, 2);
  EXPECT_NEAR(surfaceArea(*back), 1.0, 1e-6);
  // Texture orientation survives: uv (0.1, 0.5) samples the red column.
  const Rgb c = sampleTexture(back->texture, {0.1f, 0.5f});
  EXPECT_GT(c[0], 200);
  EXPECT_LT(c[2], 60);
  for (std::size_t i = 0; i < 4; ++i) {
    // vertex order may change; find the same position and compare its UV
    for (std::size_t k = 0; k < 4; ++k) {
      if ((back->vertices[k] - m.vertices[i]).norm() < 1e-6) {
        EXPECT_NEAR((back->uvs[k] - m.uvs[i]).norm(), 0, 1e-6);
      }
    }
  }
}

TEST(Mesh, BadFilesGiveErrorsNamingTheFile) {
  const std::string dir = std::string(LASER_TEST_OUT);
  EXPECT_EQ(loadMesh(dir + "/does_not_exist.glb").error().code, ErrorCode::FileNotFound);
  const std::string empty = dir + "/empty.obj";
  std::ofstream(empty).close();
  auto e = loadMesh(empty);
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(e.error().message.find("empty.obj"), std::string::npos);
  const std::string junk = dir + "/junk.glb";
  std::ofstream(junk) << "glTF this is not a real file";
  auto j = loadMesh(junk);
  ASSERT_FALSE(j.has_value());
  EXPECT_NE(j.error().message.find("junk.glb"), std::string::npos);
}

TEST(Mesh, LeePerrySmithLoads) {
  const std::string path = std::string(LASER_TEST_DATA) + "/head/leeperrysmith/LeePerrySmith.glb";
  auto plain = loadMesh(path);
  ASSERT_TRUE(plain.has_value()) << plain.error().message;
  EXPECT_FALSE(plain->hasTexture()) << "the GLB references no image";
  const std::string tex = std::string(LASER_TEST_DATA) + "/head/leeperrysmith/Map-COL.jpg";
  auto m = loadMesh(path, {tex, true});
  ASSERT_TRUE(m.has_value()) << m.error().message;
  // 9,279 vertices in the file; identical ones are joined on import.
  EXPECT_GE(m->vertices.size(), 9000u);
  EXPECT_LE(m->vertices.size(), 9279u);
  EXPECT_EQ(m->triangles.size(), 17684u);
  EXPECT_TRUE(m->hasNormals());
  EXPECT_TRUE(m->hasUvs());
  ASSERT_TRUE(m->hasTexture());
  EXPECT_EQ(m->texture.width, 1024);
  for (std::size_t i = 0; i < m->uvs.size(); ++i) {
    EXPECT_NEAR(m->uvs[i].y(), 1.0f - plain->uvs[i].y(), 1e-6f);
  }
  // With the flip the lips (below the nose tip, on the midline) sample the texture's red lips.
  std::size_t tip = 0;
  for (std::size_t i = 0; i < m->vertices.size(); ++i)
    if (m->vertices[i].z() > m->vertices[tip].z()) tip = i;
  double best = 1e9;
  std::size_t lip = 0;
  const Eigen::Vector3f target = m->vertices[tip] + Eigen::Vector3f(0, -0.55f, -0.35f);  // units: ~4.2 cm each
  for (std::size_t i = 0; i < m->vertices.size(); ++i) {
    const double d = (m->vertices[i] - target).norm();
    if (d < best) best = d, lip = i;
  }
  const Rgb c = sampleTexture(m->texture, m->uvs[lip]);
  EXPECT_GT(int(c[0]), int(c[1]) + 25) << "lip colour " << int(c[0]) << "," << int(c[1]) << "," << int(c[2]);
}
