// Drawing with known pixels: an unlit triangle and points placed through the intrinsics projection,
// headlight shading, and depth readback in metres.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/transform.hpp"
#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/offscreen_target.hpp"
#include "render/render_context.hpp"

namespace skinlaser::render {
namespace {

constexpr float kNear = 0.1f;
constexpr float kFar = 5.0f;

class DrawTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto context = createHeadlessContext();
    ASSERT_TRUE(context) << context.error().message;
    m_context = std::move(*context);
    m_k.width = 320;
    m_k.height = 240;
    m_k.fx = 300.0;
    m_k.fy = 300.0;
    m_k.cx = 160.0;
    m_k.cy = 120.0;
    auto target = OffscreenTarget::create(m_k.width, m_k.height);
    ASSERT_TRUE(target) << target.error().message;
    m_target = std::make_unique<OffscreenTarget>(std::move(*target));
    m_target->clear({0, 0, 0, 1});
    // Camera at the world origin, looking along world +z (OpenCV frame).
    m_view = {viewFromPose(Pose::Identity()), projectionFromIntrinsics(m_k, kNear, kFar), m_k.width, m_k.height};
  }

  Eigen::Vector3f atPixel(double u, double v, double z) const { return m_k.backProject(u, v, z).cast<float>(); }

  Image8 read() {
    auto image = m_target->readColor();
    EXPECT_TRUE(image) << image.error().message;
    return image ? *image : Image8();
  }

  std::unique_ptr<RenderContext> m_context;
  CameraIntrinsics m_k;
  std::unique_ptr<OffscreenTarget> m_target;
  ViewParams m_view;
};

bool isColor(const Image8& image, int x, int y, int r, int g, int b, int tolerance = 0) {
  const std::uint8_t* p = image.at(x, y);
  return std::abs(p[0] - r) <= tolerance && std::abs(p[1] - g) <= tolerance && std::abs(p[2] - b) <= tolerance;
}

TEST_F(DrawTest, UnlitTriangleCoversItsPixels) {
  TriangleMesh mesh;
  mesh.vertices = {atPixel(100, 60, 1.0), atPixel(260, 60, 1.0), atPixel(100, 200, 1.0)};
  mesh.triangles = {{0, 1, 2}};
  auto drawable = MeshDrawable::create(mesh);
  ASSERT_TRUE(drawable) << drawable.error().message;
  MeshStyle style;
  style.shading = Shading::Unlit;
  style.defaultColor = {255, 0, 0};
  ASSERT_TRUE(drawable->draw(m_view, style));
  const Image8 image = read();
  // Inside, near each edge (top row v = 60 is the top of the image, first rows first).
  EXPECT_TRUE(isColor(image, 110, 70, 255, 0, 0));
  EXPECT_TRUE(isColor(image, 240, 62, 255, 0, 0));
  EXPECT_TRUE(isColor(image, 102, 190, 255, 0, 0));
  // Outside: above, left, beyond the hypotenuse.
  EXPECT_TRUE(isColor(image, 150, 58, 0, 0, 0));
  EXPECT_TRUE(isColor(image, 98, 100, 0, 0, 0));
  EXPECT_TRUE(isColor(image, 200, 150, 0, 0, 0));
  // Exactly the pixels whose centres are inside: rows 60..199 on the left edge.
  EXPECT_TRUE(isColor(image, 100, 60, 255, 0, 0));
  EXPECT_TRUE(isColor(image, 100, 199, 255, 0, 0));
  EXPECT_TRUE(isColor(image, 100, 200, 0, 0, 0));
}

TEST_F(DrawTest, PointsLandOnTheirProjectedPixels) {
  Cloud cloud;
  cloud.hasColors = true;
  const int pixels[][2] = {{10, 10}, {200, 37}, {319, 239}, {0, 0}};
  for (const auto& px : pixels) {
    SurfacePoint p;
    p.x = atPixel(px[0] + 0.5, px[1] + 0.5, 1.7);
    p.c = {0, 255, 0};
    cloud.points.push_back(p);
  }
  cloud.points.push_back(SurfacePoint{Eigen::Vector3f::Constant(NAN), Eigen::Vector3f::Zero(), {255, 0, 0}});
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable) << drawable.error().message;
  EXPECT_EQ(drawable->pointCount(), 4u);  // the NaN point is skipped
  PointStyle style;
  style.pointSizePx = 1.0f;
  ASSERT_TRUE(drawable->draw(m_view, style));  // no normals: unlit even with Lambert shading
  const Image8 image = read();
  int lit = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) lit += image.at(x, y)[1] > 0 ? 1 : 0;
  EXPECT_EQ(lit, 4);
  for (const auto& px : pixels) EXPECT_TRUE(isColor(image, px[0], px[1], 0, 255, 0)) << px[0] << "," << px[1];
}

TEST_F(DrawTest, PointSizeIsInPixelsAndRoundPointsAreDiscs) {
  Cloud cloud;
  cloud.hasColors = true;
  SurfacePoint square, disc;
  square.x = atPixel(80.5, 120.5, 1.0);
  square.c = {255, 255, 255};
  disc.x = atPixel(240.5, 120.5, 1.0);
  disc.c = {255, 255, 255};
  cloud.points = {square};
  auto squares = PointCloudDrawable::create(cloud);
  cloud.points = {disc};
  auto discs = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(squares && discs);
  PointStyle style;
  style.pointSizePx = 5.0f;
  style.round = false;
  ASSERT_TRUE(squares->draw(m_view, style));
  style.pointSizePx = 9.0f;
  style.round = true;
  ASSERT_TRUE(discs->draw(m_view, style));
  const Image8 image = read();
  int squarePixels = 0, discPixels = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y)[0] > 0) ++(x < 160 ? squarePixels : discPixels);
  EXPECT_EQ(squarePixels, 25);
  EXPECT_TRUE(isColor(image, 78, 118, 255, 255, 255));
  EXPECT_TRUE(isColor(image, 82, 122, 255, 255, 255));
  EXPECT_TRUE(isColor(image, 83, 120, 0, 0, 0));
  // A 9 px disc: about pi * 4.5^2 = 64 pixels, corners of its square empty, centre row 9 wide.
  EXPECT_NEAR(discPixels, 64, 8);
  EXPECT_TRUE(isColor(image, 236, 116, 0, 0, 0));
  EXPECT_TRUE(isColor(image, 236, 120, 255, 255, 255));
  EXPECT_TRUE(isColor(image, 244, 120, 255, 255, 255));
}

TEST_F(DrawTest, WorldSizeSplatsScaleWithDistance) {
  Cloud cloud;
  cloud.hasColors = true;
  SurfacePoint nearPoint, farPoint;
  nearPoint.x = atPixel(80.5, 120.5, 1.0);
  nearPoint.c = {255, 255, 255};
  farPoint.x = atPixel(240.5, 120.5, 2.0);
  farPoint.c = {255, 255, 255};
  cloud.points = {nearPoint, farPoint};
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable);
  PointStyle style;
  style.worldRadius = 0.02f;  // 12 px diameter at 1 m with fy = 300, 6 px at 2 m
  style.round = false;
  ASSERT_TRUE(drawable->draw(m_view, style));
  const Image8 image = read();
  int nearPixels = 0, farPixels = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y)[0] > 0) ++(x < 160 ? nearPixels : farPixels);
  EXPECT_EQ(nearPixels, 144);
  EXPECT_EQ(farPixels, 36);
}

TEST_F(DrawTest, HeadlightShadingIsBrightestFacingTheCamera) {
  Cloud cloud;
  cloud.hasNormals = true;
  cloud.hasColors = true;
  SurfacePoint facing, tilted, backwards;
  facing.x = atPixel(60.5, 120.5, 1.0);
  facing.n = (-facing.x).normalized();  // towards the eye
  tilted.x = atPixel(160.5, 120.5, 1.0);
  tilted.n = Eigen::Vector3f(std::sin(1.0f), 0.0f, -std::cos(1.0f));  // 1 rad away from the view ray
  backwards.x = atPixel(260.5, 120.5, 1.0);
  backwards.n = backwards.x.normalized();  // two-sided: lit like a facing one
  for (SurfacePoint* p : {&facing, &tilted, &backwards}) {
    p->c = {200, 100, 50};
    cloud.points.push_back(*p);
  }
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable);
  PointStyle style;
  style.pointSizePx = 1.0f;
  style.ambient = 0.2f;
  ASSERT_TRUE(drawable->draw(m_view, style));
  const Image8 image = read();
  EXPECT_NEAR(image.at(60, 120)[0], 200, 1);
  EXPECT_NEAR(image.at(60, 120)[1], 100, 1);
  EXPECT_NEAR(image.at(260, 120)[0], 200, 1);
  EXPECT_NEAR(image.at(160, 120)[0], 200.0 * (0.2 + 0.8 * std::cos(1.0)), 1.5);
}

TEST_F(DrawTest, CullingLeavesOutThePointsFacingAway) {
  Cloud cloud;
  cloud.hasNormals = true;
  cloud.hasColors = true;
  SurfacePoint facing, away, noNormal;
  facing.x = atPixel(60.5, 120.5, 1.0);
  facing.n = (-facing.x).normalized();
  away.x = atPixel(160.5, 120.5, 1.0);
  away.n = Eigen::Vector3f(0.3f, 0.0f, 1.0f).normalized();  // 73 degrees from the eye's direction, away
  noNormal.x = atPixel(260.5, 120.5, 1.0);
  noNormal.n = Eigen::Vector3f::Zero();
  for (SurfacePoint* p : {&facing, &away, &noNormal}) {
    p->c = {255, 255, 255};
    cloud.points.push_back(*p);
  }
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable);
  PointStyle style;
  style.pointSizePx = 3.0f;
  style.shading = Shading::Unlit;
  style.cullBackFacing = true;
  ASSERT_TRUE(drawable->draw(m_view, style));
  Image8 image = read();
  EXPECT_TRUE(isColor(image, 60, 120, 255, 255, 255));
  EXPECT_TRUE(isColor(image, 160, 120, 0, 0, 0));
  EXPECT_TRUE(isColor(image, 260, 120, 255, 255, 255));  // no normal: kept
  style.cullBackFacing = false;
  ASSERT_TRUE(drawable->draw(m_view, style));
  image = read();
  EXPECT_TRUE(isColor(image, 160, 120, 255, 255, 255));
}

TEST_F(DrawTest, HighlightedPointsTakeTheHighlightColour) {
  Cloud cloud;
  cloud.hasColors = true;
  SurfacePoint a, gap, b;
  a.x = atPixel(80.5, 120.5, 1.0);
  gap.x = Eigen::Vector3f::Constant(NAN);  // not drawn: the flags still count it
  b.x = atPixel(240.5, 120.5, 1.0);
  a.c = b.c = {0, 0, 250};
  cloud.points = {a, gap, b};
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable);
  PointStyle style;
  style.pointSizePx = 3.0f;
  style.shading = Shading::Unlit;
  style.highlightColor = {250, 50, 200};
  const std::vector<std::uint8_t> flags = {0, 0, 1};
  ASSERT_TRUE(drawable->setHighlight(flags));
  ASSERT_TRUE(drawable->draw(m_view, style));
  Image8 image = read();
  EXPECT_TRUE(isColor(image, 80, 120, 0, 0, 250, 1));
  EXPECT_TRUE(isColor(image, 240, 120, 175, 35, 215, 2));  // 70 % of the way to the highlight colour
  // Too few flags: refused. No flags: every highlight cleared.
  const std::vector<std::uint8_t> short2 = {1, 1};
  EXPECT_FALSE(drawable->setHighlight(short2));
  ASSERT_TRUE(drawable->setHighlight({}));
  m_target->clear({0, 0, 0, 1});
  ASSERT_TRUE(drawable->draw(m_view, style));
  image = read();
  EXPECT_TRUE(isColor(image, 240, 120, 0, 0, 250, 1));
}

TEST_F(DrawTest, TheLevelOfDetailIsAnEvenSubsampleWhateverTheCloudsOrder) {
  // A 1 mm grid over 200 x 150 mm at 0.25 m (1.2 px per mm), in an order where every 32nd point lies in
  // the leftmost 6 mm: taking every 32nd point of the cloud's own order would draw that strip alone. The
  // drawable's subsample follows a space-filling curve through the points instead.
  std::vector<SurfacePoint> strip, rest;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 150; ++j) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(-0.1f + 0.001f * float(i), -0.075f + 0.001f * float(j), 0.25f);
      p.c = {255, 255, 255};
      (i < 6 ? strip : rest).push_back(p);
    }
  Cloud cloud;
  cloud.hasColors = true;
  std::size_t s = 0, r = 0;
  for (std::size_t k = 0; k < strip.size() + rest.size(); ++k)
    cloud.points.push_back(k % 32 == 0 && s < strip.size() ? strip[s++] : rest[r++]);
  auto drawable = PointCloudDrawable::create(cloud);
  ASSERT_TRUE(drawable);
  EXPECT_NEAR(drawable->pointSpacing(), 0.001f, 0.0003f);
  PointStyle style;
  style.shading = Shading::Unlit;
  style.pointSizePx = 3.0f;  // 2.5 spacings
  style.maxPoints = 1000;
  EXPECT_EQ(drawable->pointsDrawn(style), 938u);  // every 32nd of 30 000, the coarsest level
  ASSERT_TRUE(drawable->draw(m_view, style));     // splats sqrt(32) times wider: 17 px
  const Image8 image = read();
  int covered = 0, inside = 0;
  for (int y = 40; y < 200; ++y)
    for (int x = 50; x < 270; ++x) {
      ++inside;
      covered += image.at(x, y)[0] > 0 ? 1 : 0;
    }
  EXPECT_GT(double(covered) / inside, 0.98) << covered << " of " << inside;
  style.maxPoints = 0;
  EXPECT_EQ(drawable->pointsDrawn(style), 30000u);
}

TEST_F(DrawTest, LitMeshWithoutNormalsUsesFaceNormals) {
  TriangleMesh mesh;
  mesh.vertices = {atPixel(0, 0, 1.0), atPixel(320, 0, 1.0), atPixel(0, 240, 1.0), atPixel(320, 240, 1.0)};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  mesh.colors = {{100, 200, 50}, {100, 200, 50}, {100, 200, 50}, {100, 200, 50}};
  auto drawable = MeshDrawable::create(mesh);
  ASSERT_TRUE(drawable);
  MeshStyle style;
  style.ambient = 0.0f;
  ASSERT_TRUE(drawable->draw(m_view, style));
  const Image8 image = read();
  // At the principal point the plane faces the eye: full colour.
  EXPECT_NEAR(image.at(160, 120)[1], 200, 1);
  EXPECT_NEAR(image.at(160, 120)[0], 100, 1);
  // At the corner the view ray is tilted: cos = 1 / |((u - cx) / fx, (v - cy) / fy, 1)|.
  const double c = 1.0 / Eigen::Vector3d(-159.5 / 300.0, -119.5 / 300.0, 1.0).norm();
  EXPECT_NEAR(image.at(0, 0)[1], 200.0 * c, 2.0);
}

TEST_F(DrawTest, DepthOfAPlaneIsMetricWithinAMillimetre) {
  const double z0 = 0.7537;
  TriangleMesh plane;
  plane.vertices = {{-5, -5, float(z0)}, {5, -5, float(z0)}, {-5, 5, float(z0)}, {5, 5, float(z0)}};
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  auto drawable = MeshDrawable::create(plane);
  ASSERT_TRUE(drawable);
  ASSERT_TRUE(drawable->draw(m_view));
  auto depth = m_target->readDepth(kNear, kFar);
  ASSERT_TRUE(depth) << depth.error().message;
  double worst = 0.0;
  for (int y = 0; y < depth->height; y += 3)
    for (int x = 0; x < depth->width; x += 3) worst = std::max(worst, std::abs(depth->at(x, y) - z0));
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(toMillimetres(*depth).at(160, 120), 754);
}

TEST_F(DrawTest, DepthOfATiltedPlaneMatchesRayIntersection) {
  // Plane through p0 with normal n, tilted 30 degrees about the camera's y axis, drawn from an
  // arbitrary camera pose: depth must be the camera-frame z of the ray's hit point.
  const Pose T_W_C = makePose(rotY(0.3) * rotX(-0.2), Eigen::Vector3d(0.1, -0.05, 0.2));
  m_view.view = viewFromPose(T_W_C);
  const Eigen::Vector3d p0C(0.02, -0.01, 1.1);
  const Eigen::Vector3d nC = Eigen::Vector3d(std::sin(0.52), 0.0, -std::cos(0.52));
  const Eigen::Vector3d e1 = nC.cross(Eigen::Vector3d::UnitY()).normalized(), e2 = nC.cross(e1);
  TriangleMesh plane;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d pC = p0C + 3.0 * ((i & 1) ? 1.0 : -1.0) * e1 + 3.0 * ((i & 2) ? 1.0 : -1.0) * e2;
    plane.vertices.push_back((T_W_C * pC).cast<float>());
  }
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  auto drawable = MeshDrawable::create(plane);
  ASSERT_TRUE(drawable);
  ASSERT_TRUE(drawable->draw(m_view));
  auto depth = m_target->readDepth(kNear, kFar);
  ASSERT_TRUE(depth);
  double worst = 0.0;
  int checked = 0;
  for (int y = 1; y < depth->height; y += 17) {
    for (int x = 1; x < depth->width; x += 13) {
      const Eigen::Vector3d ray = m_k.backProject(x + 0.5, y + 0.5, 1.0);
      const double z = nC.dot(p0C) / nC.dot(ray);
      if (!(z > kNear && z < kFar)) continue;
      worst = std::max(worst, std::abs(depth->at(x, y) - z));
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(DrawTest, DepthWithAnOrbitCameraAndMultisampling) {
  auto target = OffscreenTarget::create(200, 100, 4);
  ASSERT_TRUE(target);
  OrbitCamera camera;
  camera.setTarget({0.0f, 0.0f, 0.0f});
  camera.setDistance(1.25f);
  camera.setClipPlanes(0.05f, 10.0f);
  TriangleMesh plane;
  plane.vertices = {{-3, -3, 0}, {3, -3, 0}, {-3, 3, 0}, {3, 3, 0}};
  plane.triangles = {{0, 1, 2}, {1, 3, 2}};
  auto drawable = MeshDrawable::create(plane);
  ASSERT_TRUE(drawable);
  target->clear({0, 0, 0, 1});
  ASSERT_TRUE(drawable->draw({camera.viewMatrix(), camera.projectionMatrix(2.0f), 200, 100}));
  auto depth = target->readDepth(camera.nearPlane(), camera.farPlane());
  ASSERT_TRUE(depth);
  EXPECT_NEAR(depth->at(100, 50), 1.25, 1e-3);
  EXPECT_NEAR(depth->at(3, 97), 1.25, 1e-3);
}

TEST_F(DrawTest, TextureFollowsTheGltfUvConvention) {
  // 2x2 texture: top row red, green; bottom row blue, white. UV (0, 0) is the top-left texel.
  TriangleMesh mesh;
  mesh.vertices = {atPixel(0, 0, 1.0), atPixel(320, 0, 1.0), atPixel(0, 240, 1.0), atPixel(320, 240, 1.0)};
  mesh.uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  mesh.texture = Image8(2, 2, 3);
  const std::uint8_t texels[] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  std::copy(std::begin(texels), std::end(texels), mesh.texture.data.begin());
  auto drawable = MeshDrawable::create(mesh);
  ASSERT_TRUE(drawable) << drawable.error().message;
  MeshStyle style;
  style.shading = Shading::Unlit;
  ASSERT_TRUE(drawable->draw(m_view, style));
  const Image8 image = read();
  // Texel centres are at uv 0.25 and 0.75: pixels (80, 60), (240, 60), (80, 180), (240, 180).
  EXPECT_TRUE(isColor(image, 80, 60, 255, 0, 0, 3));
  EXPECT_TRUE(isColor(image, 240, 60, 0, 255, 0, 3));
  EXPECT_TRUE(isColor(image, 80, 180, 0, 0, 255, 3));
  EXPECT_TRUE(isColor(image, 240, 180, 255, 255, 255, 3));
}

}  // namespace
}  // namespace skinlaser::render
