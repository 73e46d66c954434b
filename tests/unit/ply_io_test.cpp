// PLY reader/writer: round trips, big-endian and foreign files, and a corpus of malformed files.
#include <gtest/gtest.h>

#include <filesystem>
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

Cloud makeTestCloud(std::size_t n, bool normals, bool colors, bool labels) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> pos(-2.0f, 2.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  Cloud cloud;
  cloud.hasNormals = normals;
  cloud.hasColors = colors;
  for (std::size_t i = 0; i < n; ++i) {
    SurfacePoint p;
    p.x = Eigen::Vector3f(pos(rng), pos(rng), pos(rng)) * 0.1234567f;
    if (normals) p.n = Eigen::Vector3f(pos(rng), pos(rng), pos(rng)).normalized();
    if (colors) p.c = {std::uint8_t(byte(rng)), std::uint8_t(byte(rng)), std::uint8_t(byte(rng))};
    cloud.points.push_back(p);
    if (labels) cloud.labels.push_back(int(i % 7) - 1);  // includes -1
  }
  // Awkward values: a NaN position, tiny and huge magnitudes, the extreme labels.
  cloud.points[1].x.y() = std::numeric_limits<float>::quiet_NaN();
  cloud.points[2].x = Eigen::Vector3f(1e-30f, -3.4e38f, 0.1f);
  if (labels) {
    cloud.labels[3] = std::numeric_limits<std::int32_t>::min();
    cloud.labels[4] = std::numeric_limits<std::int32_t>::max();
  }
  cloud.width = std::uint32_t(n);
  cloud.height = 1;
  return cloud;
}

TEST(PlyIo, BinaryRoundTripPreservesPositionsNormalsColoursLabels) {
  const Cloud cloud = makeTestCloud(500, true, true, true);
  const std::string path = outPath("roundtrip_binary.ply");
  ASSERT_TRUE(writePly(path, cloud, CloudFileFormat::Binary));
  EXPECT_NE(readBytes(path).find("format binary_little_endian 1.0"), std::string::npos);
  auto back = readPly(path);
  ASSERT_TRUE(back) << back.error().message;
  expectSameCloud(cloud, *back);
  EXPECT_EQ(back->width, 500u);
  EXPECT_EQ(back->height, 1u);
}

TEST(PlyIo, AsciiRoundTripPreservesPositionsNormalsColoursLabels) {
  const Cloud cloud = makeTestCloud(300, true, true, true);
  const std::string path = outPath("roundtrip_ascii.ply");
  ASSERT_TRUE(writePly(path, cloud, CloudFileFormat::Ascii));
  EXPECT_NE(readBytes(path).find("format ascii 1.0"), std::string::npos);
  auto back = readCloud(path);
  ASSERT_TRUE(back) << back.error().message;
  expectSameCloud(cloud, *back);
}

TEST(PlyIo, PositionsOnlyRoundTripHasNoNormalsColoursOrLabels) {
  const Cloud cloud = makeTestCloud(50, false, false, false);
  for (auto format : {CloudFileFormat::Binary, CloudFileFormat::Ascii}) {
    const std::string path = outPath("positions_only.ply");
    ASSERT_TRUE(writeCloud(path, cloud, format));
    const std::string text = readBytes(path);
    EXPECT_EQ(text.find("nx"), std::string::npos);
    EXPECT_EQ(text.find("red"), std::string::npos);
    auto back = readCloud(path);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_FALSE(back->hasNormals);
    EXPECT_FALSE(back->hasColors);
    EXPECT_TRUE(back->labels.empty());
    expectSameCloud(cloud, *back);
  }
}

TEST(PlyIo, EmptyCloudRoundTrips) {
  Cloud cloud;
  cloud.hasNormals = true;
  const std::string path = outPath("empty_cloud.ply");
  ASSERT_TRUE(writePly(path, cloud));
  auto back = readPly(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(back->empty());
  EXPECT_TRUE(back->hasNormals);
}

TEST(PlyIo, ReadsBigEndianBinaryWithDoublesAndFloatColours) {
  std::string bytes =
      "ply\r\nformat binary_big_endian 1.0\r\ncomment made by hand\r\nobj_info test\r\n"
      "element vertex 3\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
      "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
      "property float red\r\nproperty float green\r\nproperty float blue\r\nproperty float alpha\r\n"
      "property uint label\r\nend_header\r\n";
  const double xyz[3][3] = {{0.5, -1.25, 2.0}, {1e-3, 2e-3, 3e-3}, {-7.0, 8.0, 9.5}};
  const float rgb[3][3] = {{1.0f, 0.0f, 0.5f}, {0.2f, 0.4f, 0.6f}, {2.0f, -1.0f, 1.0f}};  // out of range clamps
  const std::uint32_t labels[3] = {0, 17, 0xffffffffu};
  for (int i = 0; i < 3; ++i) {
    for (double v : xyz[i]) appendBigEndian(bytes, v);
    appendBigEndian(bytes, 0.0f);
    appendBigEndian(bytes, 0.0f);
    appendBigEndian(bytes, 1.0f);
    for (float v : rgb[i]) appendBigEndian(bytes, v);
    appendBigEndian(bytes, 1.0f);
    appendBigEndian(bytes, labels[i]);
  }
  auto cloud = readPly(writeFixture("big_endian.ply", bytes));
  ASSERT_TRUE(cloud) << cloud.error().message;
  ASSERT_EQ(cloud->size(), 3u);
  EXPECT_TRUE(cloud->hasNormals);
  EXPECT_TRUE(cloud->hasColors);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(cloud->points[std::size_t(i)].x[k], float(xyz[i][k]));
  EXPECT_EQ(cloud->points[0].n, Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(cloud->points[0].c, (Rgb{255, 0, 128}));
  EXPECT_EQ(cloud->points[1].c, (Rgb{51, 102, 153}));
  EXPECT_EQ(cloud->points[2].c, (Rgb{255, 0, 255}));
  ASSERT_EQ(cloud->labels.size(), 3u);
  EXPECT_EQ(cloud->labels[1], 17);
  EXPECT_EQ(cloud->labels[2], -1);  // uint32 bit pattern kept
}

// A vertex element with unknown scalar and list properties, surrounded by other elements.
std::string plyHeaderWithExtras(const char* format) {
  return std::string("ply\nformat ") + format +
         " 1.0\n"
         "element material 2\nproperty uchar ambient_red\nproperty list uchar float coefficients\n"
         "element vertex 2\nproperty float x\nproperty short quality\nproperty float y\n"
         "property list uint int neighbours\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nproperty uchar alpha\nproperty double confidence\nproperty float nx\n"
         "element face 2\nproperty list uchar int vertex_indices\nproperty int flags\n"
         "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
         "end_header\n";
}

void expectExtrasCloud(const Expected<Cloud>& cloud) {
  ASSERT_TRUE(cloud) << cloud.error().message;
  ASSERT_EQ(cloud->size(), 2u);
  EXPECT_FALSE(cloud->hasNormals);  // nx alone is not a normal
  EXPECT_TRUE(cloud->hasColors);
  EXPECT_TRUE(cloud->labels.empty());
  EXPECT_EQ(cloud->points[0].x, Eigen::Vector3f(1.5f, 2.5f, 3.5f));
  EXPECT_EQ(cloud->points[1].x, Eigen::Vector3f(-1.0f, -2.0f, -3.0f));
  EXPECT_EQ(cloud->points[0].c, (Rgb{10, 20, 30}));
  EXPECT_EQ(cloud->points[1].c, (Rgb{40, 50, 60}));
  EXPECT_EQ(cloud->points[0].n, Eigen::Vector3f::Zero());
}

TEST(PlyIo, AsciiSkipsUnknownPropertiesListsAndOtherElements) {
  const std::string bytes = plyHeaderWithExtras("ascii") +
                            "7 3 0.1 0.2 0.3\n"
                            "8 0\n"
                            "1.5 -3 2.5 2 1 0 3.5 10 20 30 255 0.99 0.5\n"
                            "  -1 +4 -2.0 0 -3e0 40 50 60 128 1e-3 -0.5  \r\n"
                            "3 0 1 0 5\n"
                            "4 0 1 1 0 -1\n"
                            "0 1\n";
  expectExtrasCloud(readPly(writeFixture("extras_ascii.ply", bytes)));
}

TEST(PlyIo, BinarySkipsUnknownPropertiesListsAndOtherElements) {
  std::string bytes = plyHeaderWithExtras("binary_little_endian");
  // materials
  bytes += char(7);
  bytes += char(2);
  appendLittleEndian(bytes, 0.5f);
  appendLittleEndian(bytes, 0.25f);
  bytes += char(8);
  bytes += char(0);
  // vertices
  auto vertex = [&](float x, float y, float z, std::vector<std::int32_t> nb, Rgb c) {
    appendLittleEndian(bytes, x);
    appendLittleEndian(bytes, std::int16_t(-3));
    appendLittleEndian(bytes, y);
    appendLittleEndian(bytes, std::uint32_t(nb.size()));
    for (auto v : nb) appendLittleEndian(bytes, v);
    appendLittleEndian(bytes, z);
    bytes.append(reinterpret_cast<const char*>(c.data()), 3);
    bytes += char(255);
    appendLittleEndian(bytes, 0.75);
    appendLittleEndian(bytes, 0.5f);
  };
  vertex(1.5f, 2.5f, 3.5f, {1, 0}, {10, 20, 30});
  vertex(-1.0f, -2.0f, -3.0f, {}, {40, 50, 60});
  // faces, edge
  for (int f = 0; f < 2; ++f) {
    bytes += char(3 + f);
    for (int k = 0; k < 3 + f; ++k) appendLittleEndian(bytes, std::int32_t(k));
    appendLittleEndian(bytes, std::int32_t(f));
  }
  appendLittleEndian(bytes, std::int32_t(0));
  appendLittleEndian(bytes, std::int32_t(1));
  expectExtrasCloud(readPly(writeFixture("extras_binary.ply", bytes)));

  // Truncating the last element (the edge) is detected even though the vertices are complete.
  const std::string path = writeFixture("extras_binary_truncated.ply", bytes.substr(0, bytes.size() - 2));
  auto bad = readPly(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("extras_binary_truncated.ply"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("truncated"), std::string::npos) << bad.error().message;
}

TEST(PlyIo, WriterRejectsInconsistentInput) {
  Cloud cloud = makeTestCloud(10, false, false, true);
  cloud.labels.pop_back();
  auto r = writePly(outPath("bad_labels.ply"), cloud);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  auto c =
      writePly(outPath("compressed.ply"), makeTestCloud(10, false, false, false), CloudFileFormat::BinaryCompressed);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::Unsupported);
  auto dir = writePly(outPath("no_such_dir/x.ply"), makeTestCloud(10, false, false, false));
  ASSERT_FALSE(dir);
  EXPECT_EQ(dir.error().code, ErrorCode::Io);
  EXPECT_NE(dir.error().message.find("no_such_dir/x.ply"), std::string::npos);
}

std::string header(const char* format, const char* count,
                   const char* props =
                       "property float x\nproperty float y\n"
                       "property float z\n") {
  return std::string("ply\nformat ") + format + " 1.0\nelement vertex " + count + "\n" + props + "end_header\n";
}

std::vector<BadFile> plyCorpus() {
  std::string tenPoints;
  for (int i = 0; i < 5 * 3; ++i) appendLittleEndian(tenPoints, float(i));
  std::string faceTruncated =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 3; ++i) appendLittleEndian(faceTruncated, 1.0f);
  faceTruncated += char(200);  // 200 indices announced, 2 present
  appendLittleEndian(faceTruncated, std::int32_t(0));
  appendLittleEndian(faceTruncated, std::int32_t(1));
  return {
      {"empty.ply", "", "empty file"},
      {"wrong_magic.ply", "plx\nformat ascii 1.0\nend_header\n", "bad magic"},
      {"binary_garbage.ply", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), "bad magic"},
      {"magic_only.ply", "ply", "bad magic"},
      {"missing_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "missing end_header"},
      {"no_format.ply", "ply\nelement vertex 0\nproperty float x\nend_header\n", "no 'format'"},
      {"unknown_format.ply", header("binary_middle_endian", "1"), "unknown format"},
      {"bad_version.ply", "ply\nformat ascii 2.0\nend_header\n", "unsupported version"},
      {"header_only.ply", header("binary_little_endian", "3"), "truncated"},
      {"header_only_ascii.ply", header("ascii", "3"), "truncated"},
      {"truncated_body.ply", header("binary_little_endian", "10") + tenPoints,
       "need at least 120 bytes of data, the file has 60"},
      {"truncated_face_list.ply", faceTruncated, "needs 800 more bytes, only 8 remain"},
      {"bad_count.ply", header("ascii", "abc") + "1 2 3\n", "bad element count 'abc'"},
      {"negative_count.ply", header("ascii", "-3") + "1 2 3\n", "bad element count"},
      {"overflow_count.ply", header("ascii", "99999999999999999999999") + "1 2 3\n", "bad element count"},
      {"huge_count.ply", header("binary_little_endian", "4000000000") + tenPoints, "48000000000 bytes"},
      {"huge_count_ascii.ply", header("ascii", "4000000000") + "1 2 3\n", "absurd counts"},
      {"garbage_number.ply", header("ascii", "2") + "1 2 3\n4 five 6\n", "line 9: value 'five'"},
      {"nan_in_uchar.ply",
       header("ascii", "1",
              "property float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\n") +
           "1 2 3 300 0 0\n",
       "'300'"},
      {"truncated_ascii.ply", header("ascii", "2") + "1 2 3\n4     5\n",
       "truncated data: ended at element 'vertex' #1"},
      {"huge_ascii_list.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uint int vertex_indices\nend_header\n1 2 3\n4000000000 1 2 3\n",
       "impossible list count"},
      {"float_list_count.ply",
       "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n1 0\n",
       "bad list count type"},
      {"unknown_type.ply", header("ascii", "1", "property float128 x\n") + "1\n", "unknown property type"},
      {"property_first.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"},
      {"bad_keyword.ply", "ply\nformat ascii 1.0\nvertices 3\nend_header\n", "unexpected header keyword"},
      {"no_vertex.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
       "no 'vertex' element"},
      {"no_z.ply", header("ascii", "1", "property float x\nproperty float y\n") + "1 2\n", "no 'z' property"},
      {"list_x.ply",
       header("ascii", "1", "property list uchar float x\nproperty float y\nproperty float z\n") + "0 1 2\n",
       "is a list"},
  };
}

TEST(PlyIo, MalformedCorpusGivesErrorsNamingFileAndProblem) {
  expectCorpusRejected(plyCorpus(), readPly);
}

TEST(PlyIo, MissingFileAndDirectoryAreErrors) {
  const std::string missing = outPath("does_not_exist.ply");
  auto r = readCloud(missing);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::FileNotFound);
  EXPECT_NE(r.error().message.find("does_not_exist.ply"), std::string::npos);
  std::filesystem::create_directories(outPath("a_directory.ply"));
  auto d = readPly(outPath("a_directory.ply"));
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("a_directory.ply"), std::string::npos);
}

// Every prefix and many corrupted copies of valid files either load or fail with the file's name; none crash.
TEST(PlyIo, TruncationsAndBitFlipsNeverCrash) {
  std::mt19937 rng(7);
  std::size_t loaded = 0, rejected = 0;
  for (auto format : {CloudFileFormat::Binary, CloudFileFormat::Ascii}) {
    const std::string path = outPath("fuzz_source.ply");
    ASSERT_TRUE(writePly(path, makeTestCloud(20, true, true, true), format));
    std::string good = readBytes(path);
    good += readBytes(writeFixture("x.ply", plyHeaderWithExtras("ascii")));  // trailing junk after the data
    for (const std::string& v : fuzzVariants(good, 300, 11, plyCorpus(), rng)) {
      const std::string fuzzPath = writeFixture("fuzz_case.ply", v);
      auto r = readPly(fuzzPath);
      if (r) {
        ++loaded;
        EXPECT_LE(r->size(), v.size());
      } else {
        ++rejected;
        EXPECT_NE(r.error().message.find("fuzz_case.ply"), std::string::npos) << r.error().message;
      }
    }
  }
  std::cout << "PLY fuzz: " << loaded << " loaded, " << rejected << " rejected\n";
  EXPECT_GT(rejected, 0u);
}

}  // namespace
}  // namespace skinlaser
