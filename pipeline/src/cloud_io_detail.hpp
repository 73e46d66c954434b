#pragma once
// Pieces the PLY and PCD readers and writers share: error messages that name the format and the file,
// splitting header and data lines into words, strict number parsing, byte-order aware loads and stores,
// and the writers' input checks. Internal to the pipeline library (see also the detail functions of
// pipeline/cloud_io.hpp).
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser::detail {

/// An error about one file: "<format> '<path>': <what>".
inline tl::unexpected<Error> fileError(ErrorCode code, std::string_view format, const std::string& path,
                                       const std::string& what) {
  return makeError(code, std::string(format) + " '" + path + "': " + what);
}

/// The next line of `bytes` from `pos`, without its '\n'; pos moves past the line break (or to the end).
inline std::string_view nextLine(std::string_view bytes, std::size_t& pos) {
  std::size_t end = bytes.find('\n', pos);
  if (end == std::string_view::npos) end = bytes.size();
  const std::string_view line = bytes.substr(pos, end - pos);
  pos = std::min(end + 1, bytes.size());
  return line;
}

/// The words of a line, separated by runs of the characters in `separators`; `words` is reused.
inline void splitWords(std::string_view line, std::string_view separators, std::vector<std::string_view>& words) {
  words.clear();
  const auto isSeparator = [&](char ch) { return separators.find(ch) != std::string_view::npos; };
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSeparator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSeparator(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
}

inline std::vector<std::string_view> splitWords(std::string_view line, std::string_view separators) {
  std::vector<std::string_view> words;
  splitWords(line, separators, words);
  return words;
}

/// A whole decimal unsigned integer (no sign, no trailing characters).
inline bool parseUnsigned(std::string_view s, std::uint64_t& out) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

/// A whole decimal number (a leading '+' allowed). With asFloat the text is rounded to float directly, which
/// is exact for shortest round-trip text (a detour through double is not always).
inline bool parseNumber(std::string_view s, double& out, bool asFloat) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  if (asFloat) {
    float f = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), end, f);
    out = f;
    return ec == std::errc() && ptr == end;
  }
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
}

/// The value of type T stored at p, its bytes reversed first when `swap` is set.
template <class T>
T loadBytes(const char* p, bool swap) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if (swap) std::reverse(b.begin(), b.end());
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

template <class T>
T loadLittleEndian(const char* p) {
  return loadBytes<T>(p, std::endian::native == std::endian::big);
}

template <class T>
void appendLittleEndian(std::string& out, T v) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
  out.append(b.data(), sizeof(T));
}

/// Appends the shortest text that reads back as v.
template <class T>
void appendText(std::string& out, T v) {
  char buf[48];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, ec == std::errc() ? ptr : buf);
}

/// A cloud to be written has either no labels or one per point.
inline Expected<void> checkLabelCount(std::string_view format, const std::string& path, const Cloud& cloud) {
  if (!cloud.labels.empty() && cloud.labels.size() != cloud.points.size())
    return fileError(ErrorCode::InvalidArgument, format, path,
                     "cloud has " + std::to_string(cloud.labels.size()) + " labels for " +
                         std::to_string(cloud.points.size()) + " points");
  return {};
}

}  // namespace skinlaser::detail
