// One recorded frame's three files (docs/recording_format.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "devices/rgbd_recording.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/json_geometry.hpp"
#include "pipeline/ur_pose.hpp"

namespace skinlaser::devices {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "skinlaser-rgbd-frame";
constexpr int kVersion = 1;

std::string stem(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu", index);
  return name;
}

Error corrupt(const fs::path& file, const std::string& what) {
  return Error{ErrorCode::FileCorrupt, file.string() + ": " + what};
}

/// The value at key with the expected JSON type, or an error naming the file and the key.
template <class T>
Expected<T> field(const json& j, const char* key, const fs::path& file) {
  const auto it = j.find(key);
  if (it == j.end()) return tl::unexpected(corrupt(file, std::string("missing key \"") + key + "\""));
  try {
    if constexpr (std::is_same_v<T, double>) {
      if (!it->is_number()) throw std::runtime_error("not a number");
      const double v = it->get<double>();
      if (!std::isfinite(v)) throw std::runtime_error("not finite");
      return v;
    } else if constexpr (std::is_integral_v<T>) {
      if (!it->is_number_integer() ||
          (it->is_number_integer() && !it->is_number_unsigned() && it->get<long long>() < 0))
        throw std::runtime_error("not a non-negative integer");
      return it->get<T>();
    } else {
      return it->get<T>();
    }
  } catch (const std::exception& e) {
    return tl::unexpected(corrupt(file, std::string("key \"") + key + "\": " + e.what()));
  }
}

}  // namespace

fs::path colorPath(const fs::path& dir, std::size_t index) {
  return dir / (stem(index) + "_color.png");
}
fs::path depthPath(const fs::path& dir, std::size_t index) {
  return dir / (stem(index) + "_depth.png");
}
fs::path metadataPath(const fs::path& dir, std::size_t index) {
  return dir / (stem(index) + ".json");
}

Expected<void> writeRecordedFrame(const fs::path& dir, std::size_t index, const RgbdFrame& frame) {
  if (auto ok = validateFrame(frame); !ok) return ok;
  if (auto ok = writePng(colorPath(dir, index).string(), frame.color); !ok) return ok;
  if (auto ok = writePng16(depthPath(dir, index).string(), frame.depth); !ok) return ok;
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["index"] = index;
  j["sequence"] = frame.sequence;
  j["timestamp"] = frame.timestamp;
  j["color"] = colorPath(dir, index).filename().string();
  j["depth"] = depthPath(dir, index).filename().string();
  j["depth_unit"] = 0.001;
  j["intrinsics"] = intrinsicsToJson(frame.K);
  if (frame.T_B_C) {
    j["T_B_C"] = poseToJson(*frame.T_B_C);
    j["T_B_C_ur"] = toUrPose(*frame.T_B_C).v;
  } else {
    j["T_B_C"] = nullptr;
    j["T_B_C_ur"] = nullptr;
  }
  // Written whole (temporary name, then renamed), after both images.
  return writeFileAtomic(metadataPath(dir, index).string(), j.dump(2) + "\n");
}

Expected<RgbdFrame> readRecordedFrame(const fs::path& dir, std::size_t index) {
  const fs::path file = metadataPath(dir, index);
  std::ifstream in(file);
  if (!in) return makeError(ErrorCode::FileNotFound, file.string() + ": no such file");
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::parse_error& e) {
    return tl::unexpected(corrupt(file, std::string("not valid JSON: ") + e.what()));
  }
  if (!j.is_object()) return tl::unexpected(corrupt(file, "not a JSON object"));
  auto format = field<std::string>(j, "format", file);
  if (!format) return tl::unexpected(format.error());
  if (*format != kFormat) return tl::unexpected(corrupt(file, "format is \"" + *format + "\", not " + kFormat));
  auto version = field<int>(j, "version", file);
  if (!version) return tl::unexpected(version.error());
  if (*version != kVersion)
    return tl::unexpected(corrupt(file, "version " + std::to_string(*version) + " unsupported"));
  auto sequence = field<std::uint64_t>(j, "sequence", file);
  auto timestamp = field<double>(j, "timestamp", file);
  auto depthUnit = field<double>(j, "depth_unit", file);
  if (!sequence) return tl::unexpected(sequence.error());
  if (!timestamp) return tl::unexpected(timestamp.error());
  if (!depthUnit) return tl::unexpected(depthUnit.error());
  if (*depthUnit != 0.001) return tl::unexpected(corrupt(file, "depth_unit must be 0.001 (millimetres)"));
  auto K = intrinsicsFromJson(j.value("intrinsics", json()));
  if (!K) return tl::unexpected(corrupt(file, K.error().message));
  RgbdFrame frame;
  frame.sequence = *sequence;
  frame.timestamp = *timestamp;
  frame.K = *K;
  const auto pose = j.find("T_B_C");
  if (pose != j.end() && !pose->is_null()) {
    auto T = poseFromJson(*pose);
    if (!T) return tl::unexpected(corrupt(file, "T_B_C: " + T.error().message));
    frame.T_B_C = *T;
    const auto ur = j.find("T_B_C_ur");
    if (ur != j.end() && !ur->is_null()) {
      UrPose v;
      try {
        v.v = ur->get<std::array<double, 6>>();
      } catch (const std::exception& e) {
        return tl::unexpected(corrupt(file, std::string("T_B_C_ur must be 6 numbers: ") + e.what()));
      }
      const Pose fromVector = fromUrPose(v);
      if (!fromVector.matrix().allFinite() || (fromVector.matrix() - T->matrix()).norm() > 1e-6)
        return tl::unexpected(corrupt(file, "T_B_C and T_B_C_ur disagree"));
    }
  }

  auto color = readImage(colorPath(dir, index).string());
  if (!color) return tl::unexpected(color.error());
  if (color->width != frame.K.width || color->height != frame.K.height)
    return tl::unexpected(corrupt(colorPath(dir, index), "image is " + std::to_string(color->width) + "x" +
                                                             std::to_string(color->height) + ", the metadata says " +
                                                             std::to_string(frame.K.width) + "x" +
                                                             std::to_string(frame.K.height)));
  frame.color = std::move(*color);
  auto depth = readPng16(depthPath(dir, index).string());
  if (!depth) return tl::unexpected(depth.error());
  if (depth->width != frame.K.width || depth->height != frame.K.height)
    return tl::unexpected(corrupt(depthPath(dir, index), "image is " + std::to_string(depth->width) + "x" +
                                                             std::to_string(depth->height) + ", the metadata says " +
                                                             std::to_string(frame.K.width) + "x" +
                                                             std::to_string(frame.K.height)));
  frame.depth = std::move(*depth);
  return frame;
}

}  // namespace skinlaser::devices
