#pragma once
// Point-cloud files: PLY (ascii, binary little/big endian) and PCD (ascii, binary, binary_compressed).
// Hand-written readers that never trust a header: every size is checked against the file before
// anything is allocated, and every failure names the file and the exact problem.
#include <string>
#include <string_view>

#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"

namespace skinlaser {

enum class CloudFileFormat {
  Binary,            ///< PLY binary_little_endian, PCD DATA binary
  Ascii,             ///< PLY ascii, PCD DATA ascii
  BinaryCompressed,  ///< PCD DATA binary_compressed (LZF); not available for PLY
};

/// Reads a .ply or .pcd file (chosen by the extension, case-insensitive).
/// NaN positions are kept; organized PCD files keep their width x height layout.
/// hasNormals / hasColors are true only when the file carried normals / colours; labels are filled
/// only when the file has a `label` property (PLY) or field (PCD).
Expected<Cloud> readCloud(const std::string& path);

/// Writes a .ply or .pcd file (chosen by the extension). Normals, colours and labels are written when
/// the cloud has them (hasNormals, hasColors, labels.size() == size()); positions always.
Expected<void> writeCloud(const std::string& path, const Cloud& cloud,
                          CloudFileFormat format = CloudFileFormat::Binary);

/// PLY 1.0: vertex element with x y z, optional nx ny nz, red green blue (uchar or float 0..1) and
/// int label; other properties (lists included) and other elements (faces...) are skipped.
Expected<Cloud> readPly(const std::string& path);
/// Writes PLY with x y z [nx ny nz] [red green blue] [label] (float, uchar, int). Binary or Ascii.
Expected<void> writePly(const std::string& path, const Cloud& cloud, CloudFileFormat format = CloudFileFormat::Binary);

/// PCD 0.5 .. 0.7: fields x y z, normal_x normal_y normal_z, rgb / rgba (packed 0x00RRGGBB as float
/// or integer), label; other fields (COUNT > 1 and "_" padding included) are skipped.
Expected<Cloud> readPcd(const std::string& path);
/// Writes PCD 0.7 with x y z [normal_x normal_y normal_z] (F 4) [rgb] (U 4, 0x00RRGGBB) [label] (U 4, the
/// int32 bit pattern), as PCL writes them; organized clouds keep WIDTH x HEIGHT.
Expected<void> writePcd(const std::string& path, const Cloud& cloud, CloudFileFormat format = CloudFileFormat::Binary);

/// Writes bytes to `path` through `path`.tmp and a rename, so a reader sees the old file or the whole new
/// one, never half of it.
Expected<void> writeFileAtomic(const std::string& path, std::string_view bytes);

namespace detail {
// Shared by ply_io.cpp and pcd_io.cpp; not part of the public API.

/// The whole content of a regular file (errors: missing, not a regular file, empty, unreadable).
Expected<std::string> readFileBytes(const std::string& path);
/// Writes bytes to a file, replacing it.
Expected<void> writeFileBytes(const std::string& path, std::string_view bytes);
/// A short, printable excerpt of untrusted text for error messages.
std::string quoteExcerpt(std::string_view text);
}  // namespace detail

}  // namespace skinlaser
