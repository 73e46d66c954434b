// PCD (PCL's point cloud data format, versions 0.5-0.7) reader and writer: DATA ascii, binary and
// binary_compressed (LZF, fields stored one after another). Sizes implied by the header are checked
// against the file before allocating; every read is bounds-checked.
#include <liblzf/lzf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cloud_io_detail.hpp"
#include "pipeline/cloud_io.hpp"

namespace skinlaser {

namespace {

constexpr std::uint64_t kMaxValuesPerPoint = 1u << 16;
// One LZF back-reference (3 bytes) expands to at most 264 bytes, so no block expands more than 88x.
constexpr std::uint64_t kLzfMaxExpansion = 88;

enum class PcdData { Ascii, Binary, BinaryCompressed };

struct PcdField {
  std::string name;
  char type = 'F';            ///< F, I or U
  std::uint32_t size = 4;     ///< bytes per value: 1, 2, 4, 8
  std::uint32_t count = 1;    ///< values per point
  std::size_t offset = 0;     ///< byte offset inside an interleaved (binary) point
  std::size_t soaOffset = 0;  ///< byte offset of this field's block in binary_compressed data
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0;
  std::uint64_t height = 1;
  std::uint64_t points = 0;
  PcdData data = PcdData::Ascii;
  std::size_t dataOffset = 0;
  std::size_t dataLine = 1;
  std::size_t pointSize = 0;  ///< bytes per point
  std::size_t valuesPerPoint = 0;
};

constexpr std::string_view kFormat = "PCD";
constexpr std::string_view kSeparators = " \t\r";

tl::unexpected<Error> corrupt(const std::string& path, const std::string& what) {
  return detail::fileError(ErrorCode::FileCorrupt, kFormat, path, what);
}

bool isPlainInteger(std::string_view s) {
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

bool isKnownKey(std::string_view key) {
  static constexpr std::array<std::string_view, 11> kKeys = {
      "VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  return std::find(kKeys.begin(), kKeys.end(), key) != kKeys.end();
}

Expected<PcdHeader> parseHeader(const std::string& path, std::string_view bytes) {
  PcdHeader h;
  std::vector<std::string_view> names, sizes, types, counts;
  bool haveWidth = false, havePoints = false, sawKey = false;
  std::size_t pos = 0;
  std::size_t lineNo = 0;
  while (pos < bytes.size()) {
    const std::string_view line = detail::nextLine(bytes, pos);
    ++lineNo;
    const std::vector<std::string_view> w = detail::splitWords(line, kSeparators);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string where = "header line " + std::to_string(lineNo) + " " + detail::quoteExcerpt(line);
    if (!isKnownKey(w[0])) {
      if (!sawKey) return corrupt(path, "bad magic: not a PCD header, " + where);
      return corrupt(path, where + ": unknown header keyword");
    }
    sawKey = true;
    const std::string_view key = w[0];
    const std::vector<std::string_view> args(w.begin() + 1, w.end());
    if (key == "VERSION") {
      double v = 0;
      if (args.size() != 1 || !detail::parseNumber(args[0], v, false) || v < 0.45 || v > 0.75)
        return detail::fileError(ErrorCode::Unsupported, kFormat, path, where + ": unsupported version");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = args;
    } else if (key == "SIZE") {
      sizes = args;
    } else if (key == "TYPE") {
      types = args;
    } else if (key == "COUNT") {
      counts = args;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::uint64_t v = 0;
      if (args.size() != 1 || !detail::parseUnsigned(args[0], v)) return corrupt(path, where + ": bad number");
      if (key == "WIDTH") {
        h.width = v;
        haveWidth = true;
      } else if (key == "HEIGHT") {
        h.height = v;
      } else {
        h.points = v;
        havePoints = true;
      }
    } else if (key == "VIEWPOINT") {
      // Sensor pose; not applied to the points (PCL does not either).
    } else {  // DATA ends the header
      if (args.size() != 1) return corrupt(path, where + ": expected 'DATA ascii|binary|binary_compressed'");
      if (args[0] == "ascii") {
        h.data = PcdData::Ascii;
      } else if (args[0] == "binary") {
        h.data = PcdData::Binary;
      } else if (args[0] == "binary_compressed") {
        h.data = PcdData::BinaryCompressed;
      } else {
        return detail::fileError(ErrorCode::Unsupported, kFormat, path,
                                 where + ": unknown DATA format " + detail::quoteExcerpt(args[0]));
      }
      h.dataOffset = pos;
      h.dataLine = lineNo + 1;

      // Fields.
      if (names.empty()) return corrupt(path, "header has no FIELDS line");
      if (sizes.size() != names.size())
        return corrupt(path, "header/count mismatch: " + std::to_string(names.size()) + " FIELDS but " +
                                 std::to_string(sizes.size()) + " SIZE entries");
      if (types.size() != names.size())
        return corrupt(path, "header/count mismatch: " + std::to_string(names.size()) + " FIELDS but " +
                                 std::to_string(types.size()) + " TYPE entries");
      if (!counts.empty() && counts.size() != names.size())
        return corrupt(path, "header/count mismatch: " + std::to_string(names.size()) + " FIELDS but " +
                                 std::to_string(counts.size()) + " COUNT entries");
      std::uint64_t offset = 0, values = 0;
      for (std::size_t i = 0; i < names.size(); ++i) {
        PcdField f;
        f.name = std::string(names[i]);
        std::uint64_t size = 0, count = 1;
        if (!detail::parseUnsigned(sizes[i], size) || (size != 1 && size != 2 && size != 4 && size != 8))
          return corrupt(path, "field '" + f.name + "': bad SIZE " + detail::quoteExcerpt(sizes[i]));
        if (types[i].size() != 1 || std::string_view("FIU").find(types[i][0]) == std::string_view::npos)
          return corrupt(path, "field '" + f.name + "': bad TYPE " + detail::quoteExcerpt(types[i]));
        f.type = types[i][0];
        if (f.type == 'F' && size != 4 && size != 8)
          return corrupt(path, "field '" + f.name + "': TYPE F needs SIZE 4 or 8, not " + std::to_string(size));
        if (!counts.empty() && (!detail::parseUnsigned(counts[i], count) || count == 0 || count > kMaxValuesPerPoint))
          return corrupt(path, "field '" + f.name + "': bad COUNT " + detail::quoteExcerpt(counts[i]));
        f.size = std::uint32_t(size);
        f.count = std::uint32_t(count);
        f.offset = std::size_t(offset);
        offset += size * count;
        values += count;
        if (values > kMaxValuesPerPoint)
          return corrupt(path,
                         "absurd point layout: more than " + std::to_string(kMaxValuesPerPoint) + " values per point");
        h.fields.push_back(std::move(f));
      }
      h.pointSize = std::size_t(offset);
      h.valuesPerPoint = std::size_t(values);

      // Point count and layout.
      if (!haveWidth && !havePoints) return corrupt(path, "header has neither WIDTH nor POINTS");
      if (!haveWidth) {
        h.width = h.points;
        h.height = 1;
      }
      if (h.width > std::numeric_limits<std::uint32_t>::max() || h.height > std::numeric_limits<std::uint32_t>::max())
        return corrupt(path, "absurd WIDTH " + std::to_string(h.width) + " / HEIGHT " + std::to_string(h.height));
      const std::uint64_t wh = h.width * h.height;
      if (!havePoints) h.points = wh;
      if (h.points != wh)
        return corrupt(path, "header/count mismatch: WIDTH x HEIGHT = " + std::to_string(h.width) + " x " +
                                 std::to_string(h.height) + " = " + std::to_string(wh) + " but POINTS " +
                                 std::to_string(h.points));
      if (h.points > std::numeric_limits<std::uint32_t>::max())
        return detail::fileError(ErrorCode::Unsupported, kFormat, path,
                                 std::to_string(h.points) + " points exceed the 2^32 limit");
      return h;
    }
  }
  if (!sawKey) return corrupt(path, "bad magic: no PCD header found");
  return corrupt(path, "header has no DATA line (header not terminated)");
}

using detail::loadLittleEndian;

double loadValue(const char* p, const PcdField& f) {
  switch (f.type) {
    case 'F':
      return f.size == 4 ? double(loadLittleEndian<float>(p)) : loadLittleEndian<double>(p);
    case 'I':
      switch (f.size) {
        case 1:
          return loadLittleEndian<std::int8_t>(p);
        case 2:
          return loadLittleEndian<std::int16_t>(p);
        case 4:
          return loadLittleEndian<std::int32_t>(p);
        default:
          return double(loadLittleEndian<std::int64_t>(p));
      }
    default:
      switch (f.size) {
        case 1:
          return loadLittleEndian<std::uint8_t>(p);
        case 2:
          return loadLittleEndian<std::uint16_t>(p);
        case 4:
          return loadLittleEndian<std::uint32_t>(p);
        default:
          return double(loadLittleEndian<std::uint64_t>(p));
      }
  }
}

// What each field is for.
enum Role : int { kX, kY, kZ, kNx, kNy, kNz, kRgb, kLabel, kRoleCount };

int roleOf(std::string_view name) {
  if (name == "x") return kX;
  if (name == "y") return kY;
  if (name == "z") return kZ;
  if (name == "normal_x" || name == "nx") return kNx;
  if (name == "normal_y" || name == "ny") return kNy;
  if (name == "normal_z" || name == "nz") return kNz;
  if (name == "rgb" || name == "rgba") return kRgb;
  if (name == "label") return kLabel;
  return -1;
}

Rgb unpackRgb(std::uint32_t packed) {
  return {std::uint8_t((packed >> 16) & 0xffu), std::uint8_t((packed >> 8) & 0xffu), std::uint8_t(packed & 0xffu)};
}

Expected<std::int32_t> toLabel(const std::string& path, double v, const PcdField& f, std::size_t index) {
  // PCL's uint32 labels above INT32_MAX keep their bit pattern (the writer stores int32 labels that way).
  if (f.type == 'U' && f.size == 4) return static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
  if (!std::isfinite(v) || v < -2147483648.0 || v > 2147483647.0)
    return corrupt(
        path, "point #" + std::to_string(index) + ": label " + std::to_string(v) + " is not representable as an int");
  return static_cast<std::int32_t>(std::lround(v));
}

struct Roles {
  std::array<int, kRoleCount> field;
  bool normals = false, colors = false, labels = false;
};

Expected<Roles> assignRoles(const std::string& path, const PcdHeader& h) {
  Roles r;
  r.field.fill(-1);
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const int role = roleOf(h.fields[i].name);
    if (role < 0 || r.field[std::size_t(role)] >= 0) continue;
    const PcdField& f = h.fields[i];
    if (f.count != 1)
      return corrupt(path, "field '" + f.name + "' has COUNT " + std::to_string(f.count) + ", expected 1");
    if (role == kRgb && f.size != 4)
      return corrupt(path,
                     "field '" + f.name + "' has SIZE " + std::to_string(f.size) + ", expected 4 (packed colour)");
    r.field[std::size_t(role)] = int(i);
  }
  for (int role : {kX, kY, kZ})
    if (r.field[std::size_t(role)] < 0) return corrupt(path, std::string("no '") + "xyz"[role] + "' field");
  r.normals = r.field[kNx] >= 0 && r.field[kNy] >= 0 && r.field[kNz] >= 0;
  r.colors = r.field[kRgb] >= 0;
  r.labels = r.field[kLabel] >= 0;
  return r;
}

Cloud makeCloud(const PcdHeader& h, const Roles& roles) {
  Cloud cloud;
  cloud.points.resize(static_cast<std::size_t>(h.points));
  cloud.width = std::uint32_t(h.width);
  cloud.height = std::uint32_t(h.height);
  cloud.hasNormals = roles.normals;
  cloud.hasColors = roles.colors;
  if (roles.labels) cloud.labels.resize(cloud.points.size());
  return cloud;
}

/// Fills the cloud from binary values; at(point, field) gives the address of the field's first value.
template <class At>
Expected<void> decodeBinary(const std::string& path, const PcdHeader& h, const Roles& roles, Cloud& cloud, At at) {
  auto value = [&](std::size_t i, int role) {
    const int f = roles.field[std::size_t(role)];
    return loadValue(at(i, std::size_t(f)), h.fields[std::size_t(f)]);
  };
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    SurfacePoint& p = cloud.points[i];
    p.x = Eigen::Vector3f(float(value(i, kX)), float(value(i, kY)), float(value(i, kZ)));
    if (roles.normals) p.n = Eigen::Vector3f(float(value(i, kNx)), float(value(i, kNy)), float(value(i, kNz)));
    if (roles.colors) p.c = unpackRgb(loadLittleEndian<std::uint32_t>(at(i, std::size_t(roles.field[kRgb]))));
    if (roles.labels) {
      const PcdField& f = h.fields[std::size_t(roles.field[kLabel])];
      auto label = toLabel(path, value(i, kLabel), f, i);
      if (!label) return tl::unexpected(label.error());
      cloud.labels[i] = *label;
    }
  }
  return {};
}

Expected<void> decodeAscii(const std::string& path, const PcdHeader& h, const Roles& roles, std::string_view data,
                           Cloud& cloud) {
  // Index of the first token of each field in a line.
  std::vector<std::size_t> firstToken(h.fields.size());
  std::vector<int> fieldOfToken;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    firstToken[f] = fieldOfToken.size();
    fieldOfToken.insert(fieldOfToken.end(), h.fields[f].count, int(f));
  }
  std::vector<std::string_view> tokens;
  std::vector<double> values(h.valuesPerPoint);
  std::vector<std::uint32_t> bits(h.valuesPerPoint);  // packed colours
  std::size_t pos = 0, lineNo = h.dataLine - 1, point = 0;
  const std::size_t rgbField = roles.colors ? std::size_t(roles.field[kRgb]) : h.fields.size();
  while (pos < data.size()) {
    const std::string_view line = detail::nextLine(data, pos);
    ++lineNo;
    detail::splitWords(line, kSeparators, tokens);
    if (tokens.empty()) continue;
    const auto where = [&] { return "line " + std::to_string(lineNo); };
    if (point >= cloud.points.size())
      return corrupt(path, where() + ": more data lines than POINTS " + std::to_string(h.points));
    if (tokens.size() != h.valuesPerPoint)
      return corrupt(path, where() + ": expected " + std::to_string(h.valuesPerPoint) + " values, found " +
                               std::to_string(tokens.size()));
    for (std::size_t t = 0; t < tokens.size(); ++t) {
      const PcdField& f = h.fields[std::size_t(fieldOfToken[t])];
      const auto bad = [&] {
        return where() + ": value " + detail::quoteExcerpt(tokens[t]) + " of field '" + f.name + "'";
      };
      if (std::size_t(fieldOfToken[t]) == rgbField && (f.type != 'F' || isPlainInteger(tokens[t]))) {
        // Packed colour written as its integer bit pattern (what PCL writes for rgb / rgba of TYPE U).
        double v = 0;
        if (!detail::parseNumber(tokens[t], v, false) || v < -2147483648.0 || v > 4294967295.0)
          return corrupt(path, bad() + " is not a packed colour");
        bits[t] = static_cast<std::uint32_t>(static_cast<std::int64_t>(v));
        continue;
      }
      if (!detail::parseNumber(tokens[t], values[t], f.type == 'F' && f.size == 4))
        return corrupt(path, bad() + " is not a number");
      if (f.type != 'F') {
        const double v = values[t];
        const double lo = f.type == 'U' ? 0.0 : -std::ldexp(1.0, int(f.size) * 8 - 1);
        const double hi =
            f.type == 'U' ? std::ldexp(1.0, int(f.size) * 8) - 1 : std::ldexp(1.0, int(f.size) * 8 - 1) - 1;
        if (std::floor(v) != v || v < lo || v > hi)
          return corrupt(path, bad() + " is not a valid " + f.type + std::to_string(f.size) + " integer");
      } else if (std::size_t(fieldOfToken[t]) == rgbField) {
        const float fv = float(values[t]);
        std::memcpy(&bits[t], &fv, 4);  // packed colour stored in a float's bits
      }
    }
    auto value = [&](int role) { return values[firstToken[std::size_t(roles.field[std::size_t(role)])]]; };
    SurfacePoint& p = cloud.points[point];
    p.x = Eigen::Vector3f(float(value(kX)), float(value(kY)), float(value(kZ)));
    if (roles.normals) p.n = Eigen::Vector3f(float(value(kNx)), float(value(kNy)), float(value(kNz)));
    if (roles.colors) p.c = unpackRgb(bits[firstToken[rgbField]]);
    if (roles.labels) {
      auto label = toLabel(path, value(kLabel), h.fields[std::size_t(roles.field[kLabel])], point);
      if (!label) return tl::unexpected(label.error());
      cloud.labels[point] = *label;
    }
    ++point;
  }
  if (point != cloud.points.size())
    return corrupt(path, "truncated data: POINTS " + std::to_string(h.points) + " declared, " + std::to_string(point) +
                             " data lines present");
  return {};
}

}  // namespace

Expected<Cloud> readPcd(const std::string& path) {
  auto bytes = detail::readFileBytes(path);
  if (!bytes) return tl::unexpected(bytes.error());
  const std::string_view all(*bytes);
  auto header = parseHeader(path, all);
  if (!header) return tl::unexpected(header.error());
  const PcdHeader& h = *header;
  auto roles = assignRoles(path, h);
  if (!roles) return tl::unexpected(roles.error());
  const std::string_view data = all.substr(h.dataOffset);

  // Bytes the point data needs (pointSize <= 8 * kMaxValuesPerPoint and points < 2^32: no overflow).
  const std::uint64_t needed = h.points * h.pointSize;

  if (h.data == PcdData::Ascii) {
    // Every value takes at least one character and one separator (the last separator may be missing).
    const std::uint64_t minChars = h.points * h.valuesPerPoint * 2;
    if (minChars > data.size() + 1)
      return corrupt(path, "truncated data or absurd POINTS: " + std::to_string(h.points) + " points of " +
                               std::to_string(h.valuesPerPoint) + " ascii values need at least " +
                               std::to_string(minChars - 1) + " bytes, the file has " + std::to_string(data.size()) +
                               " after the header");
    Cloud cloud = makeCloud(h, *roles);
    if (auto r = decodeAscii(path, h, *roles, data, cloud); !r) return tl::unexpected(r.error());
    return cloud;
  }

  if (h.data == PcdData::Binary) {
    if (needed > data.size())
      return corrupt(path, "truncated data: POINTS " + std::to_string(h.points) + " x " + std::to_string(h.pointSize) +
                               " bytes = " + std::to_string(needed) + " bytes expected, " +
                               std::to_string(data.size()) + " present");
    Cloud cloud = makeCloud(h, *roles);
    const char* base = data.data();
    auto at = [&](std::size_t i, std::size_t f) { return base + i * h.pointSize + h.fields[f].offset; };
    if (auto r = decodeBinary(path, h, *roles, cloud, at); !r) return tl::unexpected(r.error());
    return cloud;
  }

  // binary_compressed: uint32 compressed size, uint32 uncompressed size, LZF block of the fields one after another.
  if (data.size() < 8)
    return corrupt(path, "truncated data: binary_compressed needs an 8-byte size header, " +
                             std::to_string(data.size()) + " bytes present");
  const std::uint64_t compressedSize = loadLittleEndian<std::uint32_t>(data.data());
  const std::uint64_t uncompressedSize = loadLittleEndian<std::uint32_t>(data.data() + 4);
  if (compressedSize > data.size() - 8)
    return corrupt(path, "truncated data: LZF block of " + std::to_string(compressedSize) + " bytes declared, " +
                             std::to_string(data.size() - 8) + " present");
  if (uncompressedSize != needed)
    return corrupt(path, "LZF uncompressed size " + std::to_string(uncompressedSize) + " does not match POINTS " +
                             std::to_string(h.points) + " x " + std::to_string(h.pointSize) +
                             " bytes = " + std::to_string(needed));
  if (uncompressedSize > compressedSize * kLzfMaxExpansion)
    return corrupt(path, "LZF sizes implausible: " + std::to_string(compressedSize) +
                             " compressed bytes cannot expand to " + std::to_string(uncompressedSize));
  std::string block(static_cast<std::size_t>(uncompressedSize), '\0');
  if (uncompressedSize > 0) {
    const unsigned int got = lzf_decompress(data.data() + 8, static_cast<unsigned int>(compressedSize), block.data(),
                                            static_cast<unsigned int>(uncompressedSize));
    if (got != uncompressedSize)
      return corrupt(path, "LZF decompression failed: got " + std::to_string(got) + " of " +
                               std::to_string(uncompressedSize) + " bytes from a " + std::to_string(compressedSize) +
                               "-byte block");
  }
  PcdHeader soa = h;
  std::size_t offset = 0;
  for (auto& f : soa.fields) {
    f.soaOffset = offset;
    offset += std::size_t(f.size) * f.count * std::size_t(h.points);
  }
  Cloud cloud = makeCloud(h, *roles);
  const char* base = block.data();
  auto at = [&](std::size_t i, std::size_t f) {
    const PcdField& field = soa.fields[f];
    return base + field.soaOffset + i * std::size_t(field.size) * field.count;
  };
  if (auto r = decodeBinary(path, soa, *roles, cloud, at); !r) return tl::unexpected(r.error());
  return cloud;
}

namespace {

std::uint32_t packRgb(const Rgb& c) {
  return (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
}

}  // namespace

Expected<void> writePcd(const std::string& path, const Cloud& cloud, CloudFileFormat format) {
  if (auto ok = detail::checkLabelCount(kFormat, path, cloud); !ok) return ok;
  const bool hasLabels = !cloud.labels.empty();
  if (cloud.points.size() > std::numeric_limits<std::uint32_t>::max())
    return detail::fileError(ErrorCode::Unsupported, kFormat, path, "too many points");
  const bool organized = cloud.isOrganized();
  const std::size_t n = cloud.points.size();

  // Field list: name, TYPE; all are 4 bytes, count 1.
  std::vector<std::pair<const char*, char>> fields = {{"x", 'F'}, {"y", 'F'}, {"z", 'F'}};
  if (cloud.hasNormals) fields.insert(fields.end(), {{"normal_x", 'F'}, {"normal_y", 'F'}, {"normal_z", 'F'}});
  if (cloud.hasColors) fields.push_back({"rgb", 'U'});  // 0x00RRGGBB; PCL >= 1.11 writes rgb as U too
  if (hasLabels) fields.push_back({"label", 'U'});

  std::string out = "# .PCD v0.7 - Point Cloud Data file format (written by SkinLaser Console)\nVERSION 0.7\nFIELDS";
  for (const auto& f : fields) out += std::string(" ") + f.first;
  out += "\nSIZE";
  for (std::size_t i = 0; i < fields.size(); ++i) out += " 4";
  out += "\nTYPE";
  for (const auto& f : fields) out += std::string(" ") + f.second;
  out += "\nCOUNT";
  for (std::size_t i = 0; i < fields.size(); ++i) out += " 1";
  out += "\nWIDTH " + std::to_string(organized ? cloud.width : n) + "\nHEIGHT " +
         std::to_string(organized ? cloud.height : 1) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA ";
  out += format == CloudFileFormat::Ascii    ? "ascii\n"
         : format == CloudFileFormat::Binary ? "binary\n"
                                             : "binary_compressed\n";

  // Field k of point i as its 4-byte pattern (floats as their bits, colours packed, labels as uint32).
  auto word = [&](std::size_t i, std::size_t k) -> std::uint32_t {
    const SurfacePoint& p = cloud.points[i];
    float f = 0;
    if (k < 3) {
      f = p.x[int(k)];
    } else if (cloud.hasNormals && k < 6) {
      f = p.n[int(k - 3)];
    } else if (cloud.hasColors && k == fields.size() - (hasLabels ? 2 : 1)) {
      return packRgb(p.c);
    } else {
      return static_cast<std::uint32_t>(cloud.labels[i]);
    }
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return bits;
  };

  if (format == CloudFileFormat::Ascii) {
    out.reserve(out.size() + n * fields.size() * 10);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < fields.size(); ++k) {
        if (k) out += ' ';
        const std::uint32_t w = word(i, k);
        if (fields[k].second == 'F') {
          float f;
          std::memcpy(&f, &w, 4);
          detail::appendText(out, f);
        } else {
          detail::appendText(out, w);  // packed colour and label as unsigned integers, as PCL writes them
        }
      }
      out += '\n';
    }
  } else if (format == CloudFileFormat::Binary) {
    out.reserve(out.size() + n * fields.size() * 4);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < fields.size(); ++k) detail::appendLittleEndian(out, word(i, k));
  } else {
    std::string soa;
    soa.reserve(n * fields.size() * 4);
    for (std::size_t k = 0; k < fields.size(); ++k)
      for (std::size_t i = 0; i < n; ++i) detail::appendLittleEndian(soa, word(i, k));
    if (soa.size() > std::numeric_limits<unsigned int>::max() / 2)
      return detail::fileError(ErrorCode::Unsupported, kFormat, path, "cloud too large for binary_compressed");
    // LZF output never exceeds the input by more than one control byte per 32 literals.
    std::string block(soa.size() + soa.size() / 32 + 16, '\0');
    unsigned int compressed = 0;
    if (!soa.empty()) {
      compressed = lzf_compress(soa.data(), static_cast<unsigned int>(soa.size()), block.data(),
                                static_cast<unsigned int>(block.size()));
      if (compressed == 0) return detail::fileError(ErrorCode::Io, kFormat, path, "LZF compression failed");
    }
    detail::appendLittleEndian(out, std::uint32_t(compressed));
    detail::appendLittleEndian(out, std::uint32_t(soa.size()));
    out.append(block.data(), compressed);
  }
  return detail::writeFileBytes(path, out);
}

}  // namespace skinlaser
