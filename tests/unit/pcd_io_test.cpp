// PCD reader/writer: the real Kinect files, round trips, foreign layouts and a corpus of malformed files.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cloud_fixtures.hpp"
#include "pipeline/cloud_io.hpp"

namespace skinlaser {
namespace {

using namespace test;  // the cloud fixtures

const std::string kKinectDir = std::string(LASER_TEST_DATA) + "/rgbd/pcl_kinect_person";

/// A valid LZF stream made of literal runs only (control byte n-1, then n <= 32 bytes).
std::string lzfLiterals(const std::string& raw) {
  std::string out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out += char(n - 1);
    out.append(raw, i, n);
  }
  return out;
}

std::string compressedSection(std::uint32_t compressedSize, std::uint32_t uncompressedSize, const std::string& block) {
  std::string out;
  appendLittleEndian(out, compressedSize);
  appendLittleEndian(out, uncompressedSize);
  return out + block;
}

/// An organized width x height cloud with every attribute and a pattern of NaN pixels.
Cloud makeOrganizedCloud(std::uint32_t width, std::uint32_t height, bool normals, bool colors, bool labels) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Cloud cloud;
  cloud.width = width;
  cloud.height = height;
  cloud.hasNormals = normals;
  cloud.hasColors = colors;
  for (std::uint32_t v = 0; v < height; ++v)
    for (std::uint32_t c = 0; c < width; ++c) {
      SurfacePoint p;
      p.x = Eigen::Vector3f(u(rng) * 0.3f, u(rng) * 0.2f, 0.75f + u(rng) * 0.05f);
      if ((c + 3 * v) % 5 == 0) p.x.setConstant(std::numeric_limits<float>::quiet_NaN());
      if (normals) p.n = Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized();
      if (colors) p.c = {std::uint8_t(c * 17), std::uint8_t(v * 29), std::uint8_t(255 - c)};
      cloud.points.push_back(p);
      if (labels) cloud.labels.push_back(int(c % 4) - 1);
    }
  if (labels) cloud.labels[1] = std::numeric_limits<std::int32_t>::min();
  return cloud;
}

TEST(PcdIo, KinectPersonLoadsAsOrganizedCompressedCloudWithNaNs) {
  auto cloud = readPcd(kKinectDir + "/person.pcd");
  ASSERT_TRUE(cloud) << cloud.error().message;
  EXPECT_EQ(cloud->width, 640u);
  EXPECT_EQ(cloud->height, 480u);
  EXPECT_EQ(cloud->size(), 640u * 480u);
  EXPECT_TRUE(cloud->isOrganized());
  EXPECT_FALSE(cloud->hasNormals);
  EXPECT_FALSE(cloud->hasColors);
  EXPECT_TRUE(cloud->labels.empty());
  const std::size_t finite = countFinite(*cloud);
  std::cout << "person.pcd: " << finite << " finite points of " << cloud->size() << "\n";
  EXPECT_GT(finite, 200000u);
  EXPECT_LT(finite, 290000u);
  Eigen::Vector3f lo, hi;
  ASSERT_TRUE(bounds(*cloud, lo, hi));
  std::cout << "person.pcd bounds: " << lo.transpose() << " .. " << hi.transpose() << "\n";
  EXPECT_GT(lo.z(), 0.4f);  // Kinect v1 minimum range
  EXPECT_LT(lo.z(), 1.0f);  // the person is in front
  EXPECT_LT(hi.z(), 5.0f);  // background wall, within the sensor's range
  EXPECT_GT(lo.x(), -3.0f);
  EXPECT_LT(hi.x(), 3.0f);
  // The head and shoulders: the nearest tenth of the points sits around 0.75 m.
  std::vector<float> z;
  for (const auto& p : cloud->points)
    if (isFinite(p.x)) z.push_back(p.x.z());
  std::nth_element(z.begin(), z.begin() + z.size() / 20, z.end());
  const float nearZ = z[z.size() / 20];
  std::cout << "person.pcd: 5th percentile depth " << nearZ << " m\n";
  EXPECT_GT(nearZ, 0.6f);
  EXPECT_LT(nearZ, 1.0f);
  // Invalid pixels keep their place: a pinhole camera's x grows with the column and y with the row, so every
  // finite point in the left quarter of the image has x < 0, the right quarter x > 0, the top quarter y < 0.
  std::size_t left = 0, right = 0, top = 0, misplaced = 0;
  for (std::uint32_t v = 0; v < cloud->height; ++v)
    for (std::uint32_t u = 0; u < cloud->width; ++u) {
      const Eigen::Vector3f& p = cloud->points[std::size_t(v) * cloud->width + u].x;
      if (!isFinite(p)) continue;
      if (u < 160) misplaced += p.x() < 0 ? (++left, 0) : 1;
      if (u >= 480) misplaced += p.x() > 0 ? (++right, 0) : 1;
      if (v < 120) misplaced += p.y() < 0 ? (++top, 0) : 1;
    }
  EXPECT_GT(left, 10000u);
  EXPECT_GT(right, 10000u);
  EXPECT_GT(top, 10000u);
  EXPECT_EQ(misplaced, 0u);
  EXPECT_FALSE(isFinite(cloud->points.front().x));  // the sensor's invalid border
}

TEST(PcdIo, KinectPersonRoundTripsThroughEveryEncoding) {
  auto cloud = readCloud(kKinectDir + "/person.pcd");
  ASSERT_TRUE(cloud) << cloud.error().message;
  for (auto format : {CloudFileFormat::BinaryCompressed, CloudFileFormat::Binary, CloudFileFormat::Ascii}) {
    const std::string path = outPath("person_copy.pcd");
    ASSERT_TRUE(writePcd(path, *cloud, format));
    auto back = readPcd(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->width, 640u);
    EXPECT_EQ(back->height, 480u);
    expectSameCloud(*cloud, *back);
  }
}

TEST(PcdIo, ObjectTemplatesLoadAsAsciiClouds) {
  for (int i = 0; i < 6; ++i) {
    const std::string path = kKinectDir + "/object_template_" + std::to_string(i) + ".pcd";
    auto cloud = readCloud(path);
    ASSERT_TRUE(cloud) << cloud.error().message;
    EXPECT_GT(cloud->size(), 1100u) << path;
    EXPECT_LT(cloud->size(), 1700u) << path;
    EXPECT_EQ(cloud->height, 1u);
    EXPECT_EQ(cloud->width, cloud->size());
    EXPECT_EQ(countFinite(*cloud), cloud->size());
    EXPECT_FALSE(cloud->hasColors);
    Eigen::Vector3f lo, hi;
    ASSERT_TRUE(bounds(*cloud, lo, hi));
    EXPECT_GT(lo.z(), 0.6f) << path;
    EXPECT_LT(hi.z(), 0.9f) << path;
    EXPECT_LT((hi - lo).maxCoeff(), 0.3f) << path;  // a face, not a room
  }
}

TEST(PcdIo, OrganizedRoundTripPreservesEverythingInEachEncoding) {
  const Cloud cloud = makeOrganizedCloud(16, 9, true, true, true);
  for (auto format : {CloudFileFormat::Binary, CloudFileFormat::Ascii, CloudFileFormat::BinaryCompressed}) {
    const std::string path = outPath("organized.pcd");
    ASSERT_TRUE(writeCloud(path, cloud, format));
    const std::string text = readBytes(path);
    EXPECT_NE(text.find("VERSION 0.7\nFIELDS x y z normal_x normal_y normal_z rgb label\n"), std::string::npos);
    EXPECT_NE(text.find("WIDTH 16\nHEIGHT 9\n"), std::string::npos);
    auto back = readCloud(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->width, 16u);
    EXPECT_EQ(back->height, 9u);
    EXPECT_TRUE(back->isOrganized());
    expectSameCloud(cloud, *back);
  }
}

TEST(PcdIo, UnorganizedPositionsOnlyRoundTripKeepsNaNs) {
  Cloud cloud = makeOrganizedCloud(25, 1, false, false, false);
  cloud.width = 25;
  for (auto format : {CloudFileFormat::Binary, CloudFileFormat::Ascii, CloudFileFormat::BinaryCompressed}) {
    const std::string path = outPath("unorganized.PCD");  // extension case does not matter
    ASSERT_TRUE(writeCloud(path, cloud, format));
    EXPECT_NE(readBytes(path).find("FIELDS x y z\n"), std::string::npos);
    auto back = readCloud(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_FALSE(back->hasNormals);
    EXPECT_FALSE(back->hasColors);
    EXPECT_TRUE(back->labels.empty());
    EXPECT_EQ(back->height, 1u);
    EXPECT_EQ(countFinite(*back), countFinite(cloud));
    EXPECT_LT(countFinite(*back), back->size());
    expectSameCloud(cloud, *back);
  }
}

TEST(PcdIo, EmptyCloudRoundTrips) {
  Cloud cloud;
  for (auto format : {CloudFileFormat::Binary, CloudFileFormat::Ascii, CloudFileFormat::BinaryCompressed}) {
    const std::string path = outPath("empty_cloud.pcd");
    ASSERT_TRUE(writePcd(path, cloud, format));
    auto back = readPcd(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_TRUE(back->empty());
  }
}

std::string floatText(float f) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, f);
  return std::string(buf, ptr);
}

TEST(PcdIo, ReadsPackedColoursAsFloatBitsOrIntegers) {
  // rgb TYPE F: old PCL wrote the float whose bits are the colour, newer PCL writes the integer.
  const std::uint32_t packed = 0x00ff8040u;
  float asFloat;
  std::memcpy(&asFloat, &packed, 4);
  const std::string ascii =
      "# comment line\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
      "1 2 3 " +
      floatText(asFloat) + "\n4 5 6 " + std::to_string(0x00102030u) + "\n";
  auto a = readPcd(writeFixture("rgb_float.pcd", ascii));
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_TRUE(a->hasColors);
  EXPECT_EQ(a->points[0].c, (Rgb{0xff, 0x80, 0x40}));
  EXPECT_EQ(a->points[1].c, (Rgb{0x10, 0x20, 0x30}));

  // rgba TYPE U, alpha ignored.
  const std::string rgba =
      "VERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 1 " +
      std::to_string(0x80aabbccu) + "\n";
  auto b = readPcd(writeFixture("rgba.pcd", rgba));
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->points[0].c, (Rgb{0xaa, 0xbb, 0xcc}));

  // Binary: rgb stored as float bits with alpha 0xff (a NaN pattern for bright reds) keeps its bits.
  std::string binary =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n";
  appendLittleEndian(binary, 0.5f);
  appendLittleEndian(binary, 0.25f);
  appendLittleEndian(binary, 1.0f);
  appendLittleEndian(binary, 0xfff01020u);
  auto c = readPcd(writeFixture("rgb_binary.pcd", binary));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->points[0].c, (Rgb{0xf0, 0x10, 0x20}));
  EXPECT_EQ(c->points[0].x, Eigen::Vector3f(0.5f, 0.25f, 1.0f));
}

// A layout with doubles, padding, multi-value and unknown fields around the ones we use.
const char* kFancyHeader =
    "VERSION 0.7\nFIELDS x y z _ intensity normal_x normal_y normal_z fpfh rgb label\n"
    "SIZE 8 8 8 1 4 4 4 4 4 4 2\nTYPE F F F U F F F F F U I\nCOUNT 1 1 1 3 1 1 1 1 33 1 1\n"
    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";

struct FancyPoint {
  double x, y, z;
  float intensity, nx, ny, nz;
  std::uint32_t rgb;
  std::int16_t label;
};
const FancyPoint kFancy[3] = {{0.125, -0.5, 1.75, 9.f, 1.f, 0.f, 0.f, 0x00010203u, -7},
                              {1.0, 2.0, 3.0, 8.f, 0.f, 1.f, 0.f, 0x00ffffffu, 0},
                              {-1e-3, 0.0, 5.5, 7.f, 0.f, 0.f, -1.f, 0x00800000u, 32767}};

void expectFancy(const Expected<Cloud>& cloud) {
  ASSERT_TRUE(cloud) << cloud.error().message;
  ASSERT_EQ(cloud->size(), 3u);
  EXPECT_TRUE(cloud->hasNormals);
  EXPECT_TRUE(cloud->hasColors);
  ASSERT_EQ(cloud->labels.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const FancyPoint& f = kFancy[i];
    const SurfacePoint& p = cloud->points[i];
    EXPECT_EQ(p.x, Eigen::Vector3f(float(f.x), float(f.y), float(f.z))) << i;
    EXPECT_EQ(p.n, Eigen::Vector3f(f.nx, f.ny, f.nz)) << i;
    EXPECT_EQ(p.c, (Rgb{std::uint8_t(f.rgb >> 16), std::uint8_t(f.rgb >> 8), std::uint8_t(f.rgb)})) << i;
    EXPECT_EQ(cloud->labels[i], f.label) << i;
  }
}

TEST(PcdIo, SkipsPaddingMultiValueAndUnknownFieldsInEachEncoding) {
  // ascii
  std::string ascii = std::string(kFancyHeader) + "DATA ascii\n";
  for (const FancyPoint& f : kFancy) {
    ascii += std::to_string(f.x) + " " + std::to_string(f.y) + " " + std::to_string(f.z) + " 0 0 128 " +
             std::to_string(f.intensity) + " " + floatText(f.nx) + " " + floatText(f.ny) + " " + floatText(f.nz);
    for (int k = 0; k < 33; ++k) ascii += " " + std::to_string(k * 0.5);
    ascii += " " + std::to_string(f.rgb) + " " + std::to_string(f.label) + "\r\n";
  }
  ascii += "\n\n";  // trailing blank lines are fine
  expectFancy(readPcd(writeFixture("fancy_ascii.pcd", ascii)));

  // binary (interleaved) and binary_compressed (one field after another)
  auto appendField = [](std::string& out, const FancyPoint& f, int field) {
    switch (field) {
      case 0:
        appendLittleEndian(out, f.x);
        break;
      case 1:
        appendLittleEndian(out, f.y);
        break;
      case 2:
        appendLittleEndian(out, f.z);
        break;
      case 3:
        out.append("\x01\x02\x03", 3);
        break;
      case 4:
        appendLittleEndian(out, f.intensity);
        break;
      case 5:
        appendLittleEndian(out, f.nx);
        break;
      case 6:
        appendLittleEndian(out, f.ny);
        break;
      case 7:
        appendLittleEndian(out, f.nz);
        break;
      case 8:
        for (int k = 0; k < 33; ++k) appendLittleEndian(out, float(k));
        break;
      case 9:
        appendLittleEndian(out, f.rgb);
        break;
      default:
        appendLittleEndian(out, f.label);
        break;
    }
  };
  std::string binary = std::string(kFancyHeader) + "DATA binary\n";
  for (const FancyPoint& f : kFancy)
    for (int field = 0; field < 11; ++field) appendField(binary, f, field);
  expectFancy(readPcd(writeFixture("fancy_binary.pcd", binary)));

  std::string soa;
  for (int field = 0; field < 11; ++field)
    for (const FancyPoint& f : kFancy) appendField(soa, f, field);
  ASSERT_EQ(soa.size(), 3u * (24 + 3 + 16 + 132 + 4 + 2));
  const std::string block = lzfLiterals(soa);
  expectFancy(readPcd(writeFixture(
      "fancy_compressed.pcd", std::string(kFancyHeader) + "DATA binary_compressed\n" +
                                  compressedSection(std::uint32_t(block.size()), std::uint32_t(soa.size()), block))));
}

TEST(PcdIo, ToleratesVersion06WithoutViewpointCountOrPoints) {
  const std::string v06 =
      "# .PCD v.6 - Point Cloud Data file format\nVERSION .6\nFIELDS x y z\nSIZE 4 4 4\n"
      "TYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\nnan nan nan\n-4 -5e-1 +6\n";
  auto a = readPcd(writeFixture("v06.pcd", v06));
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_EQ(a->size(), 3u);
  EXPECT_EQ(countFinite(*a), 2u);  // the NaN point is kept, not dropped
  EXPECT_FALSE(isFinite(a->points[1].x));
  EXPECT_EQ(a->points[2].x, Eigen::Vector3f(-4.f, -0.5f, 6.f));

  const std::string noPoints =
      "VERSION 0.6\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nDATA ascii\n"
      "1 2 3\n4 5 6";  // no final newline
  auto b = readPcd(writeFixture("v06_no_points.pcd", noPoints));
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->size(), 2u);

  const std::string noWidth = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n";
  auto c = readPcd(writeFixture("v05_no_width.pcd", noWidth));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->width, 1u);
}

TEST(CloudIo, DispatchRejectsUnknownExtensions) {
  auto r = readCloud(outPath("cloud.xyz"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::Unsupported);
  EXPECT_NE(r.error().message.find("cloud.xyz"), std::string::npos);
  auto w = writeCloud(outPath("cloud"), Cloud{});
  ASSERT_FALSE(w);
  EXPECT_EQ(w.error().code, ErrorCode::Unsupported);
}

/// Header with fields x y z (float), data lines start at line 11.
std::string xyzHeader(const char* data, const char* points = "2", const char* width = nullptr) {
  return std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH ") +
         (width ? width : points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

std::string header(const char* fields, const char* size, const char* type, const char* count) {
  return std::string("VERSION 0.7\nFIELDS ") + fields + "\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count +
         "\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
}

std::vector<BadFile> pcdCorpus() {
  std::string fivePoints;
  for (int i = 0; i < 15; ++i) appendLittleEndian(fivePoints, float(i));
  std::string twoPoints;
  for (int i = 0; i < 6; ++i) appendLittleEndian(twoPoints, float(i));
  const std::string lzfTwo = lzfLiterals(twoPoints);
  return {
      {"empty.pcd", "", "empty file"},
      {"bad_magic.pcd", "hello world\nVERSION 0.7\n", "bad magic"},
      {"png.pcd", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x10", 20), "bad magic"},
      {"comments_only.pcd", "# .PCD v0.7\n# nothing else\n", "bad magic: no PCD header found"},
      {"no_data_line.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n",
       "no DATA line"},
      {"header_only_binary.pcd", xyzHeader("binary", "100"), "100 x 12 bytes = 1200 bytes expected, 0 present"},
      {"header_only_ascii.pcd", xyzHeader("ascii", "2"), "truncated data or absurd POINTS"},
      {"truncated_binary.pcd", xyzHeader("binary", "10") + fivePoints, "120 bytes expected, 60 present"},
      {"truncated_ascii_lines.pcd", xyzHeader("ascii", "3") + "1   2   3\n4   5   6\n",
       "POINTS 3 declared, 2 data lines present"},
      {"too_many_lines.pcd", xyzHeader("ascii", "1") + "1 2 3\n4 5 6\n", "line 12: more data lines than POINTS 1"},
      {"too_few_values.pcd", xyzHeader("ascii", "2") + "1 2 3\n4    5\n", "line 12: expected 3 values, found 2"},
      {"garbage_number.pcd", xyzHeader("ascii", "2") + "1 2 3\n4 x 6\n", "line 12: value 'x' of field 'y'"},
      {"garbage_suffix.pcd", xyzHeader("ascii", "1") + "1 2 3.0.0\n", "'3.0.0' of field 'z' is not a number"},
      {"fields_size_mismatch.pcd", header("x y z", "4 4", "F F F", "1 1 1"), "3 FIELDS but 2 SIZE entries"},
      {"fields_type_mismatch.pcd", header("x y z", "4 4 4", "F F F F", "1 1 1"), "3 FIELDS but 4 TYPE entries"},
      {"fields_count_mismatch.pcd", header("x y z", "4 4 4", "F F F", "1"), "3 FIELDS but 1 COUNT entries"},
      {"no_fields.pcd", "VERSION 0.7\nSIZE 4\nTYPE F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1\n", "no FIELDS line"},
      {"missing_x.pcd", header("a y z", "4 4 4", "F F F", "1 1 1"), "no 'x' field"},
      {"bad_size.pcd", header("x y z", "4 3 4", "F F F", "1 1 1"), "field 'y': bad SIZE '3'"},
      {"bad_type.pcd", header("x y z", "4 4 4", "F X F", "1 1 1"), "field 'y': bad TYPE 'X'"},
      {"float_size_2.pcd", header("x y z", "4 4 2", "F F F", "1 1 1"), "TYPE F needs SIZE 4 or 8"},
      {"count_zero.pcd", header("x y z", "4 4 4", "F F F", "1 0 1"), "bad COUNT '0'"},
      {"count_huge.pcd", header("x y z", "4 4 4", "F F F", "1 1 4000000000"), "bad COUNT '4000000000'"},
      {"x_count_2.pcd", header("x y z", "4 4 4", "F F F", "2 1 1"), "field 'x' has COUNT 2, expected 1"},
      {"rgb_size_1.pcd", header("x y z rgb", "4 4 4 1", "F F F U", "1 1 1 1"), "expected 4 (packed colour)"},
      {"label_out_of_range.pcd",
       "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 300\n",
       "'300' of field 'label' is not a valid U1 integer"},
      {"wh_mismatch.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 2\nPOINTS 15\nDATA binary\n" + fivePoints,
       "WIDTH x HEIGHT = 10 x 2 = 20 but POINTS 15"},
      {"bad_number.pcd", xyzHeader("ascii", "1", "abc") + "1 2 3\n", "bad number"},
      {"negative_points.pcd", xyzHeader("ascii", "-1", "1") + "1 2 3\n", "bad number"},
      {"huge_points_binary.pcd", xyzHeader("binary", "4000000000") + fivePoints, "48000000000 bytes expected"},
      {"huge_points_ascii.pcd", xyzHeader("ascii", "4000000000") + "1 2 3\n", "absurd POINTS"},
      {"huge_width.pcd", xyzHeader("binary", "99999999999") + fivePoints, "absurd WIDTH 99999999999"},
      {"huge_width_height.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\nHEIGHT 4000000000\nDATA binary\n",
       "exceed the 2^32 limit"},
      {"unknown_data.pcd", xyzHeader("binary_lz4", "1") + fivePoints, "unknown DATA format 'binary_lz4'"},
      {"unsupported_version.pcd", "VERSION 0.9\n" + xyzHeader("ascii", "1") + "1 2 3\n", "unsupported version"},
      {"unknown_key.pcd", "VERSION 0.7\nFIELDS x y z\nSIZES 4 4 4\n", "unknown header keyword"},
      {"lzf_no_sizes.pcd", xyzHeader("binary_compressed") + "abcd", "needs an 8-byte size header, 4 bytes present"},
      {"lzf_compressed_size_lies.pcd", xyzHeader("binary_compressed") + compressedSection(1000, 24, lzfTwo),
       "LZF block of 1000 bytes declared, 25 present"},
      {"lzf_uncompressed_size_lies.pcd", xyzHeader("binary_compressed") + compressedSection(25, 999, lzfTwo),
       "LZF uncompressed size 999 does not match POINTS 2 x 12 bytes = 24"},
      {"lzf_implausible.pcd", xyzHeader("binary_compressed", "1000") + compressedSection(4, 12000, "\x01\x02\x03\x04"),
       "LZF sizes implausible: 4 compressed bytes cannot expand to 12000"},
      {"lzf_garbage.pcd", xyzHeader("binary_compressed") + compressedSection(10, 24, std::string(10, '\xff')),
       "LZF decompression failed"},
      {"lzf_short.pcd", xyzHeader("binary_compressed") + compressedSection(13, 24, lzfTwo.substr(0, 13)),
       "LZF decompression failed"},
      {"lzf_long.pcd", xyzHeader("binary_compressed", "1") + compressedSection(25, 12, lzfTwo),
       "LZF decompression failed"},
  };
}

TEST(PcdIo, MalformedCorpusGivesErrorsNamingFileAndProblem) {
  expectCorpusRejected(pcdCorpus(), readPcd);
}

TEST(PcdIo, MissingFileIsFileNotFound) {
  auto r = readCloud(outPath("does_not_exist.pcd"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::FileNotFound);
  EXPECT_NE(r.error().message.find("does_not_exist.pcd"), std::string::npos);
}

// Every prefix and many corrupted copies of valid files either load or fail with the file's name; none crash.
TEST(PcdIo, TruncationsAndBitFlipsNeverCrash) {
  std::mt19937 rng(11);
  std::size_t loaded = 0, rejected = 0;
  std::vector<std::string> sources;
  for (auto format : {CloudFileFormat::BinaryCompressed, CloudFileFormat::Binary, CloudFileFormat::Ascii}) {
    const std::string path = outPath("fuzz_source.pcd");
    ASSERT_TRUE(writePcd(path, makeOrganizedCloud(6, 4, true, true, true), format));
    sources.push_back(readBytes(path));
  }
  sources.push_back(readBytes(kKinectDir + "/object_template_0.pcd").substr(0, 3000));
  for (const std::string& good : sources) {
    for (const std::string& v : fuzzVariants(good, 400, 9, pcdCorpus(), rng)) {
      const std::string fuzzPath = writeFixture("fuzz_case.pcd", v);
      auto r = readPcd(fuzzPath);
      if (r) {
        ++loaded;
        EXPECT_LE(r->size(), v.size() * 88);
      } else {
        ++rejected;
        EXPECT_NE(r.error().message.find("fuzz_case.pcd"), std::string::npos) << r.error().message;
      }
    }
  }
  std::cout << "PCD fuzz: " << loaded << " loaded, " << rejected << " rejected\n";
  EXPECT_GT(loaded, 0u);
  EXPECT_GT(rejected, 0u);
}

}  // namespace
}  // namespace skinlaser
