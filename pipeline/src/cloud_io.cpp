// Point-cloud file dispatch by extension and the file helpers the PLY and PCD codecs share.
#include "pipeline/cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace skinlaser {

namespace {

// Larger files are refused rather than read into memory (no point cloud we handle comes close).
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(4) << 30;

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return ext;
}

tl::unexpected<Error> unknownExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return makeError(ErrorCode::Unsupported,
                   "'" + path + "': unknown point cloud format '" + ext + "' (expected a .ply or .pcd extension)");
}

}  // namespace

Expected<Cloud> readCloud(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") return readPly(path);
  if (ext == ".pcd") return readPcd(path);
  return unknownExtension(path);
}

Expected<void> writeCloud(const std::string& path, const Cloud& cloud, CloudFileFormat format) {
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") return writePly(path, cloud, format);
  if (ext == ".pcd") return writePcd(path, cloud, format);
  return unknownExtension(path);
}

namespace detail {

Expected<std::string> readFileBytes(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) return makeError(ErrorCode::FileNotFound, "'" + path + "': no such file");
  if (!fs::is_regular_file(status)) return makeError(ErrorCode::Io, "'" + path + "': not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return makeError(ErrorCode::Io, "'" + path + "': cannot get file size: " + ec.message());
  if (size == 0) return makeError(ErrorCode::FileCorrupt, "'" + path + "': empty file");
  if (size > kMaxFileBytes)
    return makeError(ErrorCode::Unsupported, "'" + path + "': file too large (" + std::to_string(size) +
                                                 " bytes, limit " + std::to_string(kMaxFileBytes) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::Io, "'" + path + "': cannot open for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
    return makeError(ErrorCode::Io,
                     "'" + path + "': read " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
  return bytes;
}

Expected<void> writeFileBytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return makeError(ErrorCode::Io, "'" + path + "': cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return makeError(ErrorCode::Io, "'" + path + "': write failed");
  return {};
}

}  // namespace detail

Expected<void> writeFileAtomic(const std::string& path, std::string_view bytes) {
  const std::string tmp = path + ".tmp";
  if (auto w = detail::writeFileBytes(tmp, bytes); !w) return w;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError(ErrorCode::Io, "'" + path + "': cannot replace it with the new file: " + ec.message());
  return {};
}

namespace detail {

std::string quoteExcerpt(std::string_view text) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (std::isprint(ch)) {
      out += char(ch);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", ch);
      out += hex;
    }
  }
  if (text.size() > kMax) out += "...";
  out += "'";
  return out;
}

}  // namespace detail

}  // namespace skinlaser
