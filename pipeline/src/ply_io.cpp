// PLY 1.0 reader and writer (ascii, binary_little_endian, binary_big_endian), written for untrusted input:
// the header is parsed completely, the data size it implies is checked against the file before any
// allocation, and every read is bounds-checked.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cloud_io_detail.hpp"
#include "pipeline/cloud_io.hpp"

namespace skinlaser {

namespace {

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  ///< item type for lists
  bool isList = false;
  PlyType countType = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::Ascii;
  std::vector<PlyElement> elements;
  std::size_t dataOffset = 0;
  std::size_t dataLine = 1;  ///< file line number where the data starts (for ascii messages)
};

std::optional<PlyType> parsePlyType(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::Int8;
  if (s == "uchar" || s == "uint8") return PlyType::UInt8;
  if (s == "short" || s == "int16") return PlyType::Int16;
  if (s == "ushort" || s == "uint16") return PlyType::UInt16;
  if (s == "int" || s == "int32") return PlyType::Int32;
  if (s == "uint" || s == "uint32") return PlyType::UInt32;
  if (s == "float" || s == "float32") return PlyType::Float32;
  if (s == "double" || s == "float64") return PlyType::Float64;
  return std::nullopt;
}

std::size_t typeSize(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 1;
}

bool isIntegerType(PlyType t) {
  return t != PlyType::Float32 && t != PlyType::Float64;
}

double typeMin(PlyType t) {
  switch (t) {
    case PlyType::Int8:
      return -128.0;
    case PlyType::Int16:
      return -32768.0;
    case PlyType::Int32:
      return -2147483648.0;
    case PlyType::UInt8:
    case PlyType::UInt16:
    case PlyType::UInt32:
      return 0.0;
    default:
      return -std::numeric_limits<double>::infinity();
  }
}

double typeMax(PlyType t) {
  switch (t) {
    case PlyType::Int8:
      return 127.0;
    case PlyType::UInt8:
      return 255.0;
    case PlyType::Int16:
      return 32767.0;
    case PlyType::UInt16:
      return 65535.0;
    case PlyType::Int32:
      return 2147483647.0;
    case PlyType::UInt32:
      return 4294967295.0;
    default:
      return std::numeric_limits<double>::infinity();
  }
}

constexpr std::string_view kFormat = "PLY";
constexpr std::string_view kSeparators = " \t";  // within a line; a line's trailing '\r' is removed first

tl::unexpected<Error> corrupt(const std::string& path, const std::string& what) {
  return detail::fileError(ErrorCode::FileCorrupt, kFormat, path, what);
}

Expected<PlyHeader> parseHeader(const std::string& path, std::string_view bytes) {
  // Magic: "ply" followed by a line break.
  if (bytes.size() < 4 || bytes.substr(0, 3) != "ply" || (bytes[3] != '\n' && bytes[3] != '\r'))
    return corrupt(path, "bad magic: expected 'ply', file starts with " + detail::quoteExcerpt(bytes.substr(0, 16)));

  PlyHeader header;
  bool haveFormat = false;
  std::size_t pos = 0;
  std::size_t lineNo = 0;
  while (pos < bytes.size()) {
    std::string_view line = detail::nextLine(bytes, pos);
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (lineNo == 1) continue;  // "ply"

    const std::vector<std::string_view> w = detail::splitWords(line, kSeparators);
    if (w.empty()) continue;
    const std::string where = "header line " + std::to_string(lineNo) + " " + detail::quoteExcerpt(line);
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3) return corrupt(path, where + ": expected 'format <encoding> 1.0'");
      if (w[1] == "ascii") {
        header.encoding = PlyEncoding::Ascii;
      } else if (w[1] == "binary_little_endian") {
        header.encoding = PlyEncoding::BinaryLittleEndian;
      } else if (w[1] == "binary_big_endian") {
        header.encoding = PlyEncoding::BinaryBigEndian;
      } else {
        return corrupt(path, where + ": unknown format " + detail::quoteExcerpt(w[1]));
      }
      if (w[2] != "1.0" && w[2] != "1")
        return detail::fileError(ErrorCode::Unsupported, kFormat, path,
                                 where + ": unsupported version " + detail::quoteExcerpt(w[2]));
      haveFormat = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) return corrupt(path, where + ": expected 'element <name> <count>'");
      PlyElement el;
      el.name = std::string(w[1]);
      if (!detail::parseUnsigned(w[2], el.count))
        return corrupt(path, where + ": bad element count " + detail::quoteExcerpt(w[2]));
      header.elements.push_back(std::move(el));
    } else if (w[0] == "property") {
      if (header.elements.empty()) return corrupt(path, where + ": property before any element");
      PlyProperty prop;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) return corrupt(path, where + ": expected 'property list <count type> <item type> <name>'");
        const auto countType = parsePlyType(w[2]);
        const auto itemType = parsePlyType(w[3]);
        if (!countType || !isIntegerType(*countType))
          return corrupt(path, where + ": bad list count type " + detail::quoteExcerpt(w[2]));
        if (!itemType) return corrupt(path, where + ": unknown property type " + detail::quoteExcerpt(w[3]));
        prop.isList = true;
        prop.countType = *countType;
        prop.type = *itemType;
        prop.name = std::string(w[4]);
      } else {
        if (w.size() != 3) return corrupt(path, where + ": expected 'property <type> <name>'");
        const auto type = parsePlyType(w[1]);
        if (!type) return corrupt(path, where + ": unknown property type " + detail::quoteExcerpt(w[1]));
        prop.type = *type;
        prop.name = std::string(w[2]);
      }
      header.elements.back().properties.push_back(std::move(prop));
    } else if (w[0] == "end_header") {
      if (!haveFormat) return corrupt(path, "header has no 'format' line");
      header.dataOffset = pos;
      header.dataLine = lineNo + 1;
      return header;
    } else {
      return corrupt(path, where + ": unexpected header keyword");
    }
  }
  return corrupt(path, "missing end_header (header not terminated)");
}

// Which vertex properties feed which point attribute.
enum Slot : int { kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kLabel, kSlotCount };

int slotOf(std::string_view name) {
  static constexpr std::array<std::string_view, kSlotCount> kNames = {"x",  "y",   "z",     "nx",   "ny",
                                                                      "nz", "red", "green", "blue", "label"};
  for (int i = 0; i < kSlotCount; ++i)
    if (name == kNames[std::size_t(i)]) return i;
  return -1;
}

double loadScalar(const char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::Int8:
      return detail::loadBytes<std::int8_t>(p, false);
    case PlyType::UInt8:
      return detail::loadBytes<std::uint8_t>(p, false);
    case PlyType::Int16:
      return detail::loadBytes<std::int16_t>(p, swap);
    case PlyType::UInt16:
      return detail::loadBytes<std::uint16_t>(p, swap);
    case PlyType::Int32:
      return detail::loadBytes<std::int32_t>(p, swap);
    case PlyType::UInt32:
      return detail::loadBytes<std::uint32_t>(p, swap);
    case PlyType::Float32:
      return detail::loadBytes<float>(p, swap);
    case PlyType::Float64:
      return detail::loadBytes<double>(p, swap);
  }
  return 0.0;
}

std::uint8_t toColorChannel(double v, PlyType t) {
  if (!std::isfinite(v)) return 0;
  if (!isIntegerType(t))
    v *= 255.0;  // float colours are 0..1
  else if (t == PlyType::UInt16 || t == PlyType::Int16)
    v /= 257.0;
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

/// Consumes the values of one element instance, storing scalar property k in values[k] (lists are skipped).
class ElementDecoder {
 public:
  virtual ~ElementDecoder() = default;
  virtual Expected<void> decode(const PlyElement& el, std::uint64_t index, double* values) = 0;
};

class BinaryDecoder final : public ElementDecoder {
 public:
  BinaryDecoder(const std::string& path, std::string_view data, bool swap) : m_path(path), m_data(data), m_swap(swap) {}

  Expected<void> decode(const PlyElement& el, std::uint64_t index, double* values) override {
    for (std::size_t k = 0; k < el.properties.size(); ++k) {
      const PlyProperty& prop = el.properties[k];
      if (prop.isList) {
        if (auto r = need(el, index, typeSize(prop.countType)); !r) return r;
        const double count = loadScalar(m_data.data() + m_pos, prop.countType, m_swap);
        m_pos += typeSize(prop.countType);
        if (count < 0)
          return corrupt(m_path, "element '" + el.name + "' #" + std::to_string(index) + ": negative list count " +
                                     std::to_string(static_cast<long long>(count)) + " for '" + prop.name + "'");
        const std::size_t bytes = static_cast<std::size_t>(count) * typeSize(prop.type);
        if (auto r = need(el, index, bytes); !r) return r;
        m_pos += bytes;
      } else {
        if (auto r = need(el, index, typeSize(prop.type)); !r) return r;
        values[k] = loadScalar(m_data.data() + m_pos, prop.type, m_swap);
        m_pos += typeSize(prop.type);
      }
    }
    return {};
  }

  /// Skips count instances of an element whose properties are all scalars.
  Expected<void> skipFixed(const PlyElement& el, std::size_t stride) {
    if (stride == 0) return {};
    const std::size_t remaining = m_data.size() - m_pos;
    if (el.count > remaining / stride)
      return corrupt(m_path, "truncated data: element '" + el.name + "' needs " + std::to_string(el.count) + " x " +
                                 std::to_string(stride) + " bytes, only " + std::to_string(remaining) + " remain");
    m_pos += static_cast<std::size_t>(el.count) * stride;
    return {};
  }

  std::size_t position() const { return m_pos; }

 private:
  Expected<void> need(const PlyElement& el, std::uint64_t index, std::size_t bytes) {
    const std::size_t remaining = m_data.size() - m_pos;
    if (bytes > remaining)
      return corrupt(m_path, "truncated data at element '" + el.name + "' #" + std::to_string(index) + " of " +
                                 std::to_string(el.count) + ": needs " + std::to_string(bytes) + " more bytes, only " +
                                 std::to_string(remaining) + " remain (data offset " + std::to_string(m_pos) + ")");
    return {};
  }

  const std::string& m_path;
  std::string_view m_data;
  bool m_swap = false;
  std::size_t m_pos = 0;
};

class AsciiDecoder final : public ElementDecoder {
 public:
  AsciiDecoder(const std::string& path, std::string_view data, std::size_t firstLine)
      : m_path(path), m_data(data), m_line(firstLine) {}

  Expected<void> decode(const PlyElement& el, std::uint64_t index, double* values) override {
    for (std::size_t k = 0; k < el.properties.size(); ++k) {
      const PlyProperty& prop = el.properties[k];
      if (prop.isList) {
        double count = 0;
        if (auto r = number(el, index, prop, prop.countType, count); !r) return r;
        if (count < 0 || count > double(m_data.size() - m_pos))
          return corrupt(m_path, "line " + std::to_string(m_line) + ": impossible list count " +
                                     std::to_string(static_cast<long long>(count)) + " for '" + prop.name +
                                     "' of element '" + el.name + "' #" + std::to_string(index));
        for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
          double item = 0;
          if (auto r = number(el, index, prop, prop.type, item); !r) return r;
        }
      } else {
        if (auto r = number(el, index, prop, prop.type, values[k]); !r) return r;
      }
    }
    return {};
  }

 private:
  Expected<void> number(const PlyElement& el, std::uint64_t index, const PlyProperty& prop, PlyType type, double& out) {
    while (m_pos < m_data.size()) {
      const char ch = m_data[m_pos];
      if (ch == '\n') ++m_line;
      if (ch != ' ' && ch != '\t' && ch != '\r' && ch != '\n') break;
      ++m_pos;
    }
    if (m_pos >= m_data.size())
      return corrupt(m_path, "truncated data: ended at element '" + el.name + "' #" + std::to_string(index) + " of " +
                                 std::to_string(el.count) + " (property '" + prop.name + "')");
    const std::size_t start = m_pos;
    while (m_pos < m_data.size() && m_data[m_pos] != ' ' && m_data[m_pos] != '\t' && m_data[m_pos] != '\r' &&
           m_data[m_pos] != '\n')
      ++m_pos;
    const std::string_view token = m_data.substr(start, m_pos - start);
    const auto where = [&] {
      return "line " + std::to_string(m_line) + ": value " + detail::quoteExcerpt(token) + " of property '" +
             prop.name + "' of element '" + el.name + "' #" + std::to_string(index);
    };
    if (!detail::parseNumber(token, out, type == PlyType::Float32))
      return corrupt(m_path, where() + " is not a number");
    if (isIntegerType(type) && (std::floor(out) != out || out < typeMin(type) || out > typeMax(type)))
      return corrupt(m_path, where() + " is not a valid integer of its declared type");
    return {};
  }

  const std::string& m_path;
  std::string_view m_data;
  std::size_t m_pos = 0;
  std::size_t m_line = 1;
};

Expected<std::int32_t> toLabel(const std::string& path, double v, PlyType t, std::uint64_t index) {
  if (isIntegerType(t)) {
    // uint32 labels above INT32_MAX keep their bit pattern.
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::int64_t>(v)));
  }
  if (!std::isfinite(v) || v < -2147483648.0 || v > 2147483647.0)
    return corrupt(path, "vertex #" + std::to_string(index) + ": label value " + std::to_string(v) +
                             " is not representable as an int");
  return static_cast<std::int32_t>(std::lround(v));
}

}  // namespace

Expected<Cloud> readPly(const std::string& path) {
  auto bytes = detail::readFileBytes(path);
  if (!bytes) return tl::unexpected(bytes.error());
  const std::string_view all(*bytes);
  auto header = parseHeader(path, all);
  if (!header) return tl::unexpected(header.error());
  const std::string_view data = all.substr(header->dataOffset);
  const bool ascii = header->encoding == PlyEncoding::Ascii;

  // Locate the vertex element and map its properties.
  const PlyElement* vertex = nullptr;
  for (const auto& el : header->elements)
    if (el.name == "vertex") {
      vertex = &el;
      break;
    }
  if (!vertex) return corrupt(path, "no 'vertex' element in the header");
  std::array<int, kSlotCount> propOfSlot;
  propOfSlot.fill(-1);
  for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
    const int slot = slotOf(vertex->properties[k].name);
    if (slot < 0 || propOfSlot[std::size_t(slot)] >= 0) continue;
    if (vertex->properties[k].isList)
      return corrupt(path, "vertex property '" + vertex->properties[k].name + "' is a list, expected a scalar");
    propOfSlot[std::size_t(slot)] = int(k);
  }
  for (int s : {kX, kY, kZ})
    if (propOfSlot[std::size_t(s)] < 0)
      return corrupt(path, std::string("vertex element has no '") + "xyz"[s] + "' property");
  const bool hasNormals = propOfSlot[kNx] >= 0 && propOfSlot[kNy] >= 0 && propOfSlot[kNz] >= 0;
  const bool hasColors = propOfSlot[kRed] >= 0 && propOfSlot[kGreen] >= 0 && propOfSlot[kBlue] >= 0;
  const bool hasLabels = propOfSlot[kLabel] >= 0;

  // Before allocating anything: the smallest data the header implies must fit in the file.
  // Binary: every scalar takes its size, every list at least its count. Ascii: every value at least two
  // characters (digit and separator), except possibly the last one.
  std::uint64_t minBytes = 0;
  for (const auto& el : header->elements) {
    std::uint64_t perInstance = 0;
    for (const auto& p : el.properties) perInstance += ascii ? 2 : typeSize(p.isList ? p.countType : p.type);
    if (perInstance == 0) continue;
    if (el.count > (std::numeric_limits<std::uint64_t>::max() - minBytes) / perInstance) {
      minBytes = std::numeric_limits<std::uint64_t>::max();
      break;
    }
    minBytes += el.count * perInstance;
  }
  if (ascii && minBytes > 0) minBytes -= 1;
  if (minBytes > data.size())
    return corrupt(path, std::string(ascii ? "truncated or absurd counts: " : "truncated data: ") +
                             "the header's element counts need at least " + std::to_string(minBytes) +
                             " bytes of data, the file has " + std::to_string(data.size()) + " after the header");
  if (vertex->count > std::numeric_limits<std::uint32_t>::max())
    return detail::fileError(ErrorCode::Unsupported, kFormat, path,
                             std::to_string(vertex->count) + " vertices exceed the 2^32 limit");

  Cloud cloud;
  cloud.points.resize(static_cast<std::size_t>(vertex->count));
  if (hasLabels) cloud.labels.resize(cloud.points.size());
  cloud.width = static_cast<std::uint32_t>(vertex->count);
  cloud.height = 1;
  cloud.hasNormals = hasNormals;
  cloud.hasColors = hasColors;

  const bool fileLittle = header->encoding == PlyEncoding::BinaryLittleEndian;
  const bool swap = fileLittle != (std::endian::native == std::endian::little);
  BinaryDecoder binary(path, data, swap);
  AsciiDecoder asciiDecoder(path, data, header->dataLine);
  ElementDecoder& decoder = ascii ? static_cast<ElementDecoder&>(asciiDecoder) : binary;

  std::vector<double> values;
  for (const auto& el : header->elements) {
    values.assign(el.properties.size(), 0.0);
    if (el.properties.empty()) continue;  // carries no data whatever its count
    if (&el != vertex) {
      bool fixed = !ascii;
      std::size_t stride = 0;
      for (const auto& p : el.properties) {
        fixed = fixed && !p.isList;
        stride += typeSize(p.type);
      }
      if (fixed) {
        if (auto r = binary.skipFixed(el, stride); !r) return tl::unexpected(r.error());
        continue;
      }
      for (std::uint64_t i = 0; i < el.count; ++i)
        if (auto r = decoder.decode(el, i, values.data()); !r) return tl::unexpected(r.error());
      continue;
    }
    auto value = [&](int slot) { return values[std::size_t(propOfSlot[std::size_t(slot)])]; };
    auto type = [&](int slot) { return el.properties[std::size_t(propOfSlot[std::size_t(slot)])].type; };
    for (std::uint64_t i = 0; i < el.count; ++i) {
      if (auto r = decoder.decode(el, i, values.data()); !r) return tl::unexpected(r.error());
      SurfacePoint& p = cloud.points[static_cast<std::size_t>(i)];
      p.x = Eigen::Vector3f(float(value(kX)), float(value(kY)), float(value(kZ)));
      if (hasNormals) p.n = Eigen::Vector3f(float(value(kNx)), float(value(kNy)), float(value(kNz)));
      if (hasColors)
        p.c = {toColorChannel(value(kRed), type(kRed)), toColorChannel(value(kGreen), type(kGreen)),
               toColorChannel(value(kBlue), type(kBlue))};
      if (hasLabels) {
        auto label = toLabel(path, value(kLabel), type(kLabel), i);
        if (!label) return tl::unexpected(label.error());
        cloud.labels[static_cast<std::size_t>(i)] = *label;
      }
    }
  }
  return cloud;
}

Expected<void> writePly(const std::string& path, const Cloud& cloud, CloudFileFormat format) {
  if (format == CloudFileFormat::BinaryCompressed)
    return detail::fileError(ErrorCode::Unsupported, kFormat, path, "binary_compressed exists only for PCD");
  if (auto ok = detail::checkLabelCount(kFormat, path, cloud); !ok) return ok;
  const bool hasLabels = !cloud.labels.empty();
  const bool ascii = format == CloudFileFormat::Ascii;
  std::string out;
  out += "ply\nformat ";
  out += ascii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment written by SkinLaser Console\n";
  out += "element vertex " + std::to_string(cloud.points.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (cloud.hasNormals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (cloud.hasColors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (hasLabels) out += "property int label\n";
  out += "end_header\n";

  const std::size_t perPoint = 12 + (cloud.hasNormals ? 12 : 0) + (cloud.hasColors ? 3 : 0) + (hasLabels ? 4 : 0);
  out.reserve(out.size() + cloud.points.size() * (ascii ? perPoint * 3 : perPoint));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const SurfacePoint& p = cloud.points[i];
    if (ascii) {
      for (int k = 0; k < 3; ++k) {
        if (k) out += ' ';
        detail::appendText(out, p.x[k]);
      }
      if (cloud.hasNormals)
        for (int k = 0; k < 3; ++k) {
          out += ' ';
          detail::appendText(out, p.n[k]);
        }
      if (cloud.hasColors)
        for (int k = 0; k < 3; ++k) {
          out += ' ';
          detail::appendText(out, unsigned(p.c[std::size_t(k)]));
        }
      if (hasLabels) {
        out += ' ';
        detail::appendText(out, cloud.labels[i]);
      }
      out += '\n';
    } else {
      for (int k = 0; k < 3; ++k) detail::appendLittleEndian(out, p.x[k]);
      if (cloud.hasNormals)
        for (int k = 0; k < 3; ++k) detail::appendLittleEndian(out, p.n[k]);
      if (cloud.hasColors) out.append(reinterpret_cast<const char*>(p.c.data()), 3);
      if (hasLabels) detail::appendLittleEndian(out, cloud.labels[i]);
    }
  }
  return detail::writeFileBytes(path, out);
}

}  // namespace skinlaser
