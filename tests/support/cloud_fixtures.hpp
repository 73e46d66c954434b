#pragma once
// Point-cloud file fixtures for the PLY and PCD tests: files written under LASER_TEST_OUT/cloud_io,
// binary fields in either byte order, cloud comparison, malformed-file corpora and their fuzzed variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser::test {

/// A path in the cloud fixture directory (created on first use).
inline std::string outPath(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(LASER_TEST_OUT) / "cloud_io";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Writes bytes to the fixture file `name` (replacing it) and returns its path.
inline std::string writeFixture(const std::string& name, const std::string& bytes) {
  const std::string path = outPath(name);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Appends the bytes of v in the given byte order.
template <class T>
void appendBytes(std::string& out, T v, std::endian order) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  if (order != std::endian::native) std::reverse(b.begin(), b.end());
  out.append(b.data(), sizeof(T));
}

template <class T>
void appendBigEndian(std::string& out, T v) {
  appendBytes(out, v, std::endian::big);
}

template <class T>
void appendLittleEndian(std::string& out, T v) {
  appendBytes(out, v, std::endian::little);
}

/// Same float, NaN included (any NaN equals any NaN).
inline bool sameFloat(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, 4) == 0;
}

/// The clouds hold the same points with the same attributes, bit for bit.
inline void expectSameCloud(const Cloud& expected, const Cloud& actual) {
  ASSERT_EQ(expected.size(), actual.size());
  EXPECT_EQ(expected.hasNormals, actual.hasNormals);
  EXPECT_EQ(expected.hasColors, actual.hasColors);
  ASSERT_EQ(expected.labels.size(), actual.labels.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const SurfacePoint& e = expected.points[i];
    const SurfacePoint& a = actual.points[i];
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(sameFloat(e.x[k], a.x[k])) << "point " << i << " x[" << k << "] " << e.x[k] << " vs " << a.x[k];
      if (expected.hasNormals) {
        ASSERT_TRUE(sameFloat(e.n[k], a.n[k])) << "point " << i << " n[" << k << "]";
      }
    }
    if (expected.hasColors) {
      ASSERT_EQ(e.c, a.c) << "point " << i;
    }
    if (!expected.labels.empty()) {
      ASSERT_EQ(expected.labels[i], actual.labels[i]) << "point " << i;
    }
  }
}

/// A malformed file: its name, its content and a phrase its error message must contain.
struct BadFile {
  const char* name;
  std::string bytes;
  const char* problem;  ///< expected in the message
};

using CloudReader = Expected<Cloud> (*)(const std::string& path);

/// Every file of the corpus is rejected with an error naming the file and the problem.
inline void expectCorpusRejected(const std::vector<BadFile>& corpus, CloudReader read) {
  for (const BadFile& bad : corpus) {
    const std::string path = writeFixture(bad.name, bad.bytes);
    auto r = read(path);
    ASSERT_FALSE(r) << bad.name << " was accepted";
    EXPECT_NE(r.error().message.find(bad.name), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(bad.problem), std::string::npos)
        << bad.name << ": expected '" << bad.problem << "' in: " << r.error().message;
    EXPECT_NE(r.error().code, ErrorCode::InvalidArgument) << r.error().message;
  }
}

/// Files a reader must survive: the prefixes of a good file (every length up to denseUpTo, then every
/// step-th), the corpus, and 250 copies of the good file with 1 to 4 bytes replaced at random.
inline std::vector<std::string> fuzzVariants(const std::string& good, std::size_t denseUpTo, std::size_t step,
                                             const std::vector<BadFile>& corpus, std::mt19937& rng) {
  std::vector<std::string> variants;
  for (std::size_t n = 0; n < good.size(); n += (n < denseUpTo ? 1 : step)) variants.push_back(good.substr(0, n));
  for (const BadFile& bad : corpus) variants.push_back(bad.bytes);
  std::uniform_int_distribution<std::size_t> at(0, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int k = 0; k < 250; ++k) {
    std::string v = good;
    for (int flips = 0; flips < 1 + k % 4; ++flips) v[at(rng)] = char(byte(rng));
    variants.push_back(v);
  }
  return variants;
}

}  // namespace skinlaser::test
