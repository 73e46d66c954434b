// The cell configuration file (TOML, read with toml++). This is the only translation unit that includes
// toml++. Reading happens in two passes: the reader checks keys, types and the shape of vectors and
// matrices (remembering where each key was written); validation then checks ranges and consistency on
// the resulting CellConfig, naming the dotted key and, when the value came from the file, its line.
#include "pipeline/cell_config.hpp"

#include <toml++/toml.h>

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace skinlaser {

double controlRateHz(ControllerGeneration generation) {
  return generation == ControllerGeneration::Cb3 ? 125.0 : 500.0;
}

const char* toString(ControllerGeneration generation) {
  return generation == ControllerGeneration::Cb3 ? "cb3" : "e-series";
}

std::string toString(const CameraBackend& backend) {
  switch (backend.kind) {
    case CameraBackend::Kind::Sim:
      return "sim";
    case CameraBackend::Kind::Recording:
      return "recording:" + backend.recordingDir;
    case CameraBackend::Kind::OpenNi2:
      return "openni2";
  }
  return "sim";
}

Expected<CameraBackend> parseCameraBackend(std::string_view text) {
  constexpr std::string_view kRecording = "recording:";
  if (text == "sim") return CameraBackend{CameraBackend::Kind::Sim, {}};
  if (text == "openni2") return CameraBackend{CameraBackend::Kind::OpenNi2, {}};
  if (text.starts_with(kRecording)) {
    const std::string_view dir = text.substr(kRecording.size());
    if (dir.empty())
      return makeError(ErrorCode::InvalidArgument,
                       "\"recording:\" needs a directory, e.g. \"recording:/data/session1\"");
    return CameraBackend{CameraBackend::Kind::Recording, std::string(dir)};
  }
  return makeError(ErrorCode::InvalidArgument,
                   "must be \"sim\", \"recording:<dir>\" or \"openni2\", got \"" + std::string(text) + "\"");
}

std::string toString(const LaserTrigger& trigger) {
  if (trigger.kind == LaserTrigger::Kind::RobotDigitalOutput)
    return "robot-digital-output:" + std::to_string(trigger.digitalOutput);
  return "sim";
}

Expected<LaserTrigger> parseLaserTrigger(std::string_view text) {
  constexpr std::string_view kOutput = "robot-digital-output:";
  if (text == "sim") return LaserTrigger{LaserTrigger::Kind::Sim, 0};
  if (text.starts_with(kOutput)) {
    const std::string_view digits = text.substr(kOutput.size());
    int n = -1;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || n < 0 || n > 7)
      return makeError(ErrorCode::InvalidArgument,
                       "\"robot-digital-output:<n>\" needs a standard digital output n in "
                       "0..7, got \"" +
                           std::string(text) + "\"");
    return LaserTrigger{LaserTrigger::Kind::RobotDigitalOutput, n};
  }
  return makeError(ErrorCode::InvalidArgument,
                   "must be \"sim\" or \"robot-digital-output:<n>\", got \"" + std::string(text) + "\"");
}

CellConfig defaultCellConfig() {
  return CellConfig{};
}

namespace {

// ---------------------------------------------------------------------------------------------------
// Equality

bool samePose(const Pose& a, const Pose& b) {
  return a.matrix() == b.matrix();
}

bool sameRobot(const RobotConfig& a, const RobotConfig& b) {
  return a.host == b.host && a.ports.dashboard == b.ports.dashboard && a.ports.primary == b.ports.primary &&
         a.ports.secondary == b.ports.secondary && a.ports.rtde == b.ports.rtde && a.controller == b.controller &&
         a.rtdeFrequency == b.rtdeFrequency && a.rtdeWatchdogMinFrequency == b.rtdeWatchdogMinFrequency &&
         a.maxToolSpeedNearFace == b.maxToolSpeedNearFace && a.realtimePriority == b.realtimePriority;
}

bool sameTof(const TofSensorConfig& a, const TofSensorConfig& b) {
  return a.device == b.device && a.position == b.position && a.direction == b.direction && a.rangeMin == b.rangeMin &&
         a.rangeMax == b.rangeMax;
}

bool sameEndEffector(const EndEffectorConfig& a, const EndEffectorConfig& b) {
  return samePose(a.T_E_C, b.T_E_C) && samePose(a.T_E_L, b.T_E_L) &&
         std::equal(a.tof.begin(), a.tof.end(), b.tof.begin(), sameTof);
}

bool sameCamera(const CameraConfig& a, const CameraConfig& b) {
  const CameraIntrinsics& i = a.intrinsics;
  const CameraIntrinsics& j = b.intrinsics;
  return i.width == j.width && i.height == j.height && i.fx == j.fx && i.fy == j.fy && i.cx == j.cx && i.cy == j.cy &&
         a.depthMin == b.depthMin && a.depthMax == b.depthMax && a.depthScale == b.depthScale &&
         a.frameRate == b.frameRate && a.backend.kind == b.backend.kind &&
         a.backend.recordingDir == b.backend.recordingDir;
}

bool sameLaser(const LaserConfig& a, const LaserConfig& b) {
  const LaserLimits& l = a.limits;
  const LaserLimits& m = b.limits;
  return l.minSpotDiameter == m.minSpotDiameter && l.maxSpotDiameter == m.maxSpotDiameter &&
         l.minPulseEnergy == m.minPulseEnergy && l.maxPulseEnergy == m.maxPulseEnergy &&
         l.minRepetitionRate == m.minRepetitionRate && l.maxRepetitionRate == m.maxRepetitionRate &&
         l.maxFluenceJPerCm2 == m.maxFluenceJPerCm2 && a.defaults.spotDiameter == b.defaults.spotDiameter &&
         a.defaults.pulseEnergy == b.defaults.pulseEnergy && a.defaults.repetitionRate == b.defaults.repetitionRate &&
         a.trigger.kind == b.trigger.kind && a.trigger.digitalOutput == b.trigger.digitalOutput &&
         a.controlHost == b.controlHost && a.controlPort == b.controlPort;
}

bool sameSafety(const SafetyConfig& a, const SafetyConfig& b) {
  return a.dangerDistance == b.dangerDistance && a.operationMin == b.operationMin && a.operationMax == b.operationMax &&
         a.freeDistance == b.freeDistance && a.standoff == b.standoff &&
         a.headTranslationTolerance == b.headTranslationTolerance &&
         a.headRotationTolerance == b.headRotationTolerance && a.maxCameraAge == b.maxCameraAge &&
         a.maxTofAge == b.maxTofAge && a.maxRobotStateAge == b.maxRobotStateAge;
}

bool sameScan(const ScanConfig& a, const ScanConfig& b) {
  return a.startJoints == b.startJoints && a.viewpoints == b.viewpoints && a.angle == b.angle &&
         a.distance == b.distance && a.jointSpeed == b.jointSpeed && a.jointAcceleration == b.jointAcceleration;
}

bool sameSim(const SimCellConfig& a, const SimCellConfig& b) {
  return a.headMesh == b.headMesh && samePose(a.T_B_H, b.T_B_H) && a.portOffset == b.portOffset;
}

// ---------------------------------------------------------------------------------------------------
// Formatting helpers

/// Shortest text that reads back as the same double.
std::string formatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

/// A TOML float literal (always with a '.' or an exponent, so it reads back as a float).
std::string tomlFloat(double v) {
  std::string s = formatNumber(v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

/// Angle in degrees for comments, 6 significant digits.
std::string degrees(double radians) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", radians * 180.0 / std::numbers::pi);
  return buf;
}

std::string tomlString(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string tomlVector(const Eigen::Vector3d& v) {
  return "[" + tomlFloat(v.x()) + ", " + tomlFloat(v.y()) + ", " + tomlFloat(v.z()) + "]";
}

std::string tomlMatrix(const Eigen::Matrix3d& R) {
  std::string s = "[\n";
  for (int r = 0; r < 3; ++r) s += "  " + tomlVector(R.row(r).transpose()) + ",\n";
  return s + "]";
}

std::string interval(double lo, double hi, bool loOpen, bool hiOpen) {
  return std::string(loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) + (hiOpen ? ")" : "]");
}

// ---------------------------------------------------------------------------------------------------
// Diagnostics: the first error ends reading (thrown as ConfigError, caught at the API boundary).

struct ConfigError {
  ErrorCode code;
  std::string message;
};

class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : m_source(std::move(source)) {}

  void remember(const std::string& key, const toml::source_region& region) {
    if (region.begin) m_positions[key] = region.begin;
  }

  /// "<source>:<line>:<column>: " if the key was read from the file, "<source>: " otherwise.
  std::string where(const std::string& key) const {
    if (m_source.empty()) return "";
    const auto it = m_positions.find(key);
    if (it == m_positions.end()) return m_source + ": ";
    return m_source + ":" + std::to_string(it->second.line) + ":" + std::to_string(it->second.column) + ": ";
  }

  [[noreturn]] void fail(const std::string& key, const std::string& reason,
                         ErrorCode code = ErrorCode::InvalidArgument) const {
    throw ConfigError{code, where(key) + key + ": " + reason};
  }

 private:
  std::string m_source;
  std::map<std::string, toml::source_position> m_positions;
};

std::string join(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

std::string indexed(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

const char* typeName(toml::node_type type) {
  switch (type) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string unknownKeyReason(std::string_view key, std::initializer_list<std::string_view> allowed) {
  std::string_view best;
  std::size_t bestDistance = SIZE_MAX;
  for (const std::string_view candidate : allowed) {
    const std::size_t d = editDistance(key, candidate);
    const std::size_t threshold = std::max<std::size_t>(1, std::max(key.size(), candidate.size()) / 3);
    if (d <= threshold && d < bestDistance) {
      best = candidate;
      bestDistance = d;
    }
  }
  if (!best.empty()) return "unknown key; did you mean '" + std::string(best) + "'?";
  std::string list;
  for (const std::string_view candidate : allowed) list += (list.empty() ? "" : ", ") + std::string(candidate);
  return "unknown key; expected one of: " + list;
}

// ---------------------------------------------------------------------------------------------------
// Reader: keys, types, shapes. Each read leaves the target untouched when the key is absent.

constexpr int kMaxPort = 65535;
constexpr int kMaxImageSize = 4096;  ///< pixels, width and height
constexpr int kMaxPortOffset = 30000;
constexpr double kRotationTolerance = 1e-6;  ///< max |R^T R - I| accepted
constexpr double kExactTolerance = 1e-12;    ///< below this a rotation/direction is kept bit for bit

double orthonormalityError(const Eigen::Matrix3d& R) {
  return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

class Reader {
 public:
  explicit Reader(Diagnostics& diag) : m_diag(diag) {}

  void checkKeys(const toml::table& table, const std::string& prefix, std::initializer_list<std::string_view> allowed,
                 std::string_view derivedNote = {}) {
    for (const auto& [k, node] : table) {
      const std::string_view name = k.str();
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      const std::string key = join(prefix, name);
      m_diag.remember(key, k.source());
      if (!derivedNote.empty() && name.find("fluence") != std::string_view::npos)
        m_diag.fail(key, "unknown key; " + std::string(derivedNote));
      m_diag.fail(key, unknownKeyReason(name, allowed));
    }
  }

  const toml::node* find(const toml::table& table, const std::string& key, std::string_view name) {
    const toml::node* node = table.get(name);
    if (node) m_diag.remember(key, node->source());
    return node;
  }

  const toml::table* table(const toml::table& parent, const std::string& prefix, std::string_view name) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(parent, key, name);
    if (!node) return nullptr;
    if (!node->is_table()) m_diag.fail(key, std::string("expected a table, got ") + typeName(node->type()));
    return node->as_table();
  }

  double numberOf(const toml::node& node, const std::string& key) {
    double v = 0.0;
    if (const auto* f = node.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = node.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      m_diag.fail(key, std::string("expected a number, got ") + typeName(node.type()));
    }
    if (!std::isfinite(v)) m_diag.fail(key, "must be a finite number, got " + formatNumber(v));
    return v;
  }

  void number(const toml::table& t, const std::string& prefix, std::string_view name, double& out) {
    const std::string key = join(prefix, name);
    if (const toml::node* node = find(t, key, name)) out = numberOf(*node, key);
  }

  /// [lo, hi] is checked again by validation; here it only words the error for values beyond 32 bits.
  void integer(const toml::table& t, const std::string& prefix, std::string_view name, int& out, int lo, int hi) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(t, key, name);
    if (!node) return;
    const auto* i = node->as_integer();
    if (!i) m_diag.fail(key, std::string("expected an integer, got ") + typeName(node->type()));
    const std::int64_t v = i->get();
    if (v < lo || v > hi)
      m_diag.fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    out = static_cast<int>(v);
  }

  /// Returns false if absent.
  bool string(const toml::table& t, const std::string& prefix, std::string_view name, std::string& out) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(t, key, name);
    if (!node) return false;
    const auto* s = node->as_string();
    if (!s) m_diag.fail(key, std::string("expected a string, got ") + typeName(node->type()));
    out = s->get();
    return true;
  }

  Eigen::Vector3d vectorOf(const toml::node& node, const std::string& key) {
    const auto* array = node.as_array();
    if (!array) m_diag.fail(key, std::string("expected an array of 3 numbers, got ") + typeName(node.type()));
    if (array->size() != 3)
      m_diag.fail(key, "expected an array of 3 numbers, got " + std::to_string(array->size()) + " elements");
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string elementKey = indexed(key, i);
      m_diag.remember(elementKey, (*array)[i].source());
      v[static_cast<Eigen::Index>(i)] = numberOf((*array)[i], elementKey);
    }
    return v;
  }

  template <std::size_t N>
  void numbers(const toml::table& t, const std::string& prefix, std::string_view name, std::array<double, N>& out) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(t, key, name);
    if (!node) return;
    const auto* array = node->as_array();
    if (!array || array->size() != N)
      m_diag.fail(key, "expected an array of " + std::to_string(N) + " numbers, got " +
                           (array ? std::to_string(array->size()) + " elements" : typeName(node->type())));
    for (std::size_t i = 0; i < N; ++i) {
      const std::string elementKey = indexed(key, i);
      m_diag.remember(elementKey, (*array)[i].source());
      out[i] = numberOf((*array)[i], elementKey);
    }
  }

  void vector(const toml::table& t, const std::string& prefix, std::string_view name, Eigen::Vector3d& out) {
    const std::string key = join(prefix, name);
    if (const toml::node* node = find(t, key, name)) out = vectorOf(*node, key);
  }

  /// A direction: any nonzero length, normalised.
  void direction(const toml::table& t, const std::string& prefix, std::string_view name, Eigen::Vector3d& out) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(t, key, name);
    if (!node) return;
    Eigen::Vector3d d = vectorOf(*node, key);
    const double n = d.norm();
    if (!(n > 1e-9)) m_diag.fail(key, "must be a nonzero vector (it is normalised on reading), got a zero vector");
    if (std::abs(n - 1.0) > kExactTolerance) d /= n;
    out = d;
  }

  /// A 3x3 rotation matrix written as 3 rows; must be orthonormal with determinant +1.
  void rotation(const toml::table& t, const std::string& prefix, std::string_view name, Eigen::Matrix3d& out) {
    const std::string key = join(prefix, name);
    const toml::node* node = find(t, key, name);
    if (!node) return;
    const auto* rows = node->as_array();
    if (!rows || rows->size() != 3)
      m_diag.fail(key, std::string("expected 3 rows of 3 numbers (a 3x3 rotation matrix), got ") +
                           (rows ? std::to_string(rows->size()) + " rows" : typeName(node->type())));
    Eigen::Matrix3d R;
    for (std::size_t r = 0; r < 3; ++r) {
      const std::string rowKey = indexed(key, r);
      m_diag.remember(rowKey, (*rows)[r].source());
      R.row(static_cast<Eigen::Index>(r)) = vectorOf((*rows)[r], rowKey).transpose();
    }
    const double err = orthonormalityError(R);
    if (err > kRotationTolerance)
      m_diag.fail(key, "is not orthonormal: R^T R differs from the identity by up to " + formatNumber(err) +
                           " (tolerance " + formatNumber(kRotationTolerance) + ")");
    if (R.determinant() < 0)
      m_diag.fail(key, "is a reflection (determinant " + formatNumber(R.determinant()) + "), not a rotation");
    if (err > kExactTolerance) R = orthonormalize(R);
    out = R;
  }

  void pose(const toml::table& parent, const std::string& prefix, std::string_view name, Pose& out) {
    const toml::table* t = table(parent, prefix, name);
    if (!t) return;
    const std::string p = join(prefix, name);
    checkKeys(*t, p, {"translation_m", "rotation"});
    Eigen::Vector3d translation = out.translation();
    Eigen::Matrix3d R = out.linear();
    vector(*t, p, "translation_m", translation);
    rotation(*t, p, "rotation", R);
    out = makePose(R, translation);
  }

  Diagnostics& diag() { return m_diag; }

 private:
  Diagnostics& m_diag;
};

void readRobot(Reader& rd, const toml::table& root, RobotConfig& robot) {
  const toml::table* t = rd.table(root, "", "robot");
  if (!t) return;
  const std::string p = "robot";
  rd.checkKeys(*t, p,
               {"host", "controller", "rtde_frequency_hz", "rtde_watchdog_min_frequency_hz",
                "max_tool_speed_near_face_m_per_s", "realtime_priority", "ports"});
  rd.string(*t, p, "host", robot.host);
  std::string controller;
  if (rd.string(*t, p, "controller", controller)) {
    if (controller == "cb3") {
      robot.controller = ControllerGeneration::Cb3;
    } else if (controller == "e-series") {
      robot.controller = ControllerGeneration::ESeries;
    } else {
      rd.diag().fail("robot.controller", "must be \"cb3\" or \"e-series\", got \"" + controller + "\"");
    }
    robot.rtdeFrequency = controlRateHz(robot.controller);  // the default follows the controller
  }
  rd.number(*t, p, "rtde_frequency_hz", robot.rtdeFrequency);
  rd.number(*t, p, "rtde_watchdog_min_frequency_hz", robot.rtdeWatchdogMinFrequency);
  rd.number(*t, p, "max_tool_speed_near_face_m_per_s", robot.maxToolSpeedNearFace);
  rd.integer(*t, p, "realtime_priority", robot.realtimePriority, 0, 99);
  if (const toml::table* ports = rd.table(*t, p, "ports")) {
    const std::string pp = "robot.ports";
    rd.checkKeys(*ports, pp, {"dashboard", "primary", "secondary", "rtde"});
    rd.integer(*ports, pp, "dashboard", robot.ports.dashboard, 1, kMaxPort);
    rd.integer(*ports, pp, "primary", robot.ports.primary, 1, kMaxPort);
    rd.integer(*ports, pp, "secondary", robot.ports.secondary, 1, kMaxPort);
    rd.integer(*ports, pp, "rtde", robot.ports.rtde, 1, kMaxPort);
  }
}

void readEndEffector(Reader& rd, const toml::table& root, EndEffectorConfig& ee) {
  const toml::table* t = rd.table(root, "", "end_effector");
  if (!t) return;
  const std::string p = "end_effector";
  rd.checkKeys(*t, p, {"camera", "laser", "tof"});
  rd.pose(*t, p, "camera", ee.T_E_C);
  rd.pose(*t, p, "laser", ee.T_E_L);
  const std::string tofKey = "end_effector.tof";
  const toml::node* node = rd.find(*t, tofKey, "tof");
  if (!node) return;
  const auto* array = node->as_array();
  if (!array)
    rd.diag().fail(tofKey,
                   std::string("expected an array of 3 tables ([[end_effector.tof]]), got ") + typeName(node->type()));
  if (array->size() != ee.tof.size())
    rd.diag().fail(tofKey, "expected exactly 3 sensors, got " + std::to_string(array->size()));
  for (std::size_t i = 0; i < ee.tof.size(); ++i) {
    const std::string key = indexed(tofKey, i);
    const toml::node& element = (*array)[i];
    rd.diag().remember(key, element.source());
    const auto* sensor = element.as_table();
    if (!sensor) rd.diag().fail(key, std::string("expected a table, got ") + typeName(element.type()));
    rd.checkKeys(*sensor, key, {"device", "position_m", "direction", "range_min_m", "range_max_m"});
    TofSensorConfig& s = ee.tof[i];
    rd.string(*sensor, key, "device", s.device);
    rd.vector(*sensor, key, "position_m", s.position);
    rd.direction(*sensor, key, "direction", s.direction);
    rd.number(*sensor, key, "range_min_m", s.rangeMin);
    rd.number(*sensor, key, "range_max_m", s.rangeMax);
  }
}

std::string resolvePath(const std::string& path, const std::filesystem::path& baseDir) {
  const std::filesystem::path p(path);
  if (baseDir.empty() || p.is_absolute()) return path;
  return (baseDir / p).lexically_normal().string();
}

void readCamera(Reader& rd, const toml::table& root, CameraConfig& camera, const std::filesystem::path& baseDir) {
  const toml::table* t = rd.table(root, "", "camera");
  if (!t) return;
  const std::string p = "camera";
  rd.checkKeys(*t, p, {"backend", "frame_rate_hz", "depth_min_m", "depth_max_m", "depth_scale_m", "intrinsics"});
  std::string backend;
  if (rd.string(*t, p, "backend", backend)) {
    auto parsed = parseCameraBackend(backend);
    if (!parsed) rd.diag().fail("camera.backend", parsed.error().message);
    if (parsed->kind == CameraBackend::Kind::Recording)
      parsed->recordingDir = resolvePath(parsed->recordingDir, baseDir);
    camera.backend = *parsed;
  }
  rd.number(*t, p, "frame_rate_hz", camera.frameRate);
  rd.number(*t, p, "depth_min_m", camera.depthMin);
  rd.number(*t, p, "depth_max_m", camera.depthMax);
  rd.number(*t, p, "depth_scale_m", camera.depthScale);
  if (const toml::table* k = rd.table(*t, p, "intrinsics")) {
    const std::string kp = "camera.intrinsics";
    rd.checkKeys(*k, kp, {"width", "height", "fx", "fy", "cx", "cy"});
    rd.integer(*k, kp, "width", camera.intrinsics.width, 1, kMaxImageSize);
    rd.integer(*k, kp, "height", camera.intrinsics.height, 1, kMaxImageSize);
    rd.number(*k, kp, "fx", camera.intrinsics.fx);
    rd.number(*k, kp, "fy", camera.intrinsics.fy);
    rd.number(*k, kp, "cx", camera.intrinsics.cx);
    rd.number(*k, kp, "cy", camera.intrinsics.cy);
  }
}

constexpr std::string_view kFluenceNote =
    "fluence is derived (pulse_energy_j / spot area) and is never configured; the limit is "
    "laser.limits.max_fluence_j_per_cm2";

void readLaser(Reader& rd, const toml::table& root, LaserConfig& laser) {
  const toml::table* t = rd.table(root, "", "laser");
  if (!t) return;
  const std::string p = "laser";
  rd.checkKeys(*t, p, {"trigger", "control_host", "control_port", "limits", "defaults"}, kFluenceNote);
  rd.string(*t, p, "control_host", laser.controlHost);
  rd.integer(*t, p, "control_port", laser.controlPort, 1, kMaxPort);
  std::string trigger;
  if (rd.string(*t, p, "trigger", trigger)) {
    auto parsed = parseLaserTrigger(trigger);
    if (!parsed) rd.diag().fail("laser.trigger", parsed.error().message);
    laser.trigger = *parsed;
  }
  if (const toml::table* l = rd.table(*t, p, "limits")) {
    const std::string lp = "laser.limits";
    rd.checkKeys(*l, lp,
                 {"min_spot_diameter_m", "max_spot_diameter_m", "min_pulse_energy_j", "max_pulse_energy_j",
                  "min_repetition_rate_hz", "max_repetition_rate_hz", "max_fluence_j_per_cm2"});
    rd.number(*l, lp, "min_spot_diameter_m", laser.limits.minSpotDiameter);
    rd.number(*l, lp, "max_spot_diameter_m", laser.limits.maxSpotDiameter);
    rd.number(*l, lp, "min_pulse_energy_j", laser.limits.minPulseEnergy);
    rd.number(*l, lp, "max_pulse_energy_j", laser.limits.maxPulseEnergy);
    rd.number(*l, lp, "min_repetition_rate_hz", laser.limits.minRepetitionRate);
    rd.number(*l, lp, "max_repetition_rate_hz", laser.limits.maxRepetitionRate);
    rd.number(*l, lp, "max_fluence_j_per_cm2", laser.limits.maxFluenceJPerCm2);
  }
  if (const toml::table* d = rd.table(*t, p, "defaults")) {
    const std::string dp = "laser.defaults";
    rd.checkKeys(*d, dp, {"spot_diameter_m", "pulse_energy_j", "repetition_rate_hz"}, kFluenceNote);
    rd.number(*d, dp, "spot_diameter_m", laser.defaults.spotDiameter);
    rd.number(*d, dp, "pulse_energy_j", laser.defaults.pulseEnergy);
    rd.number(*d, dp, "repetition_rate_hz", laser.defaults.repetitionRate);
  }
}

void readSafety(Reader& rd, const toml::table& root, SafetyConfig& safety) {
  const toml::table* t = rd.table(root, "", "safety");
  if (!t) return;
  const std::string p = "safety";
  rd.checkKeys(*t, p,
               {"danger_distance_m", "operation_min_m", "operation_max_m", "free_distance_m", "standoff_m",
                "head_translation_tolerance_m", "head_rotation_tolerance_rad", "max_age"});
  rd.number(*t, p, "danger_distance_m", safety.dangerDistance);
  rd.number(*t, p, "operation_min_m", safety.operationMin);
  rd.number(*t, p, "operation_max_m", safety.operationMax);
  rd.number(*t, p, "free_distance_m", safety.freeDistance);
  rd.number(*t, p, "standoff_m", safety.standoff);
  rd.number(*t, p, "head_translation_tolerance_m", safety.headTranslationTolerance);
  rd.number(*t, p, "head_rotation_tolerance_rad", safety.headRotationTolerance);
  if (const toml::table* a = rd.table(*t, p, "max_age")) {
    const std::string ap = "safety.max_age";
    rd.checkKeys(*a, ap, {"camera_s", "tof_s", "robot_state_s"});
    rd.number(*a, ap, "camera_s", safety.maxCameraAge);
    rd.number(*a, ap, "tof_s", safety.maxTofAge);
    rd.number(*a, ap, "robot_state_s", safety.maxRobotStateAge);
  }
}

void readScan(Reader& rd, const toml::table& root, ScanConfig& scan) {
  const toml::table* t = rd.table(root, "", "scan");
  if (!t) return;
  const std::string p = "scan";
  rd.checkKeys(
      *t, p,
      {"start_joints_rad", "viewpoints", "angle_rad", "distance_m", "joint_speed_rad_s", "joint_acceleration_rad_s2"});
  rd.numbers(*t, p, "start_joints_rad", scan.startJoints);
  rd.integer(*t, p, "viewpoints", scan.viewpoints, 1, 9);
  rd.number(*t, p, "angle_rad", scan.angle);
  rd.number(*t, p, "distance_m", scan.distance);
  rd.number(*t, p, "joint_speed_rad_s", scan.jointSpeed);
  rd.number(*t, p, "joint_acceleration_rad_s2", scan.jointAcceleration);
}

void readSim(Reader& rd, const toml::table& root, SimCellConfig& sim, const std::filesystem::path& baseDir) {
  const toml::table* t = rd.table(root, "", "sim");
  if (!t) return;
  const std::string p = "sim";
  rd.checkKeys(*t, p, {"head_mesh", "head_pose", "port_offset"});
  if (rd.string(*t, p, "head_mesh", sim.headMesh) && sim.headMesh != "builtin" && !sim.headMesh.empty())
    sim.headMesh = resolvePath(sim.headMesh, baseDir);
  rd.pose(*t, p, "head_pose", sim.T_B_H);
  rd.integer(*t, p, "port_offset", sim.portOffset, 0, kMaxPortOffset);
}

// ---------------------------------------------------------------------------------------------------
// Validation: ranges and consistency.

class Checker {
 public:
  explicit Checker(const Diagnostics& diag) : m_diag(diag) {}

  void range(const std::string& key, double v, double lo, double hi, bool loOpen, bool hiOpen,
             const std::string& unit = {}) const {
    if (!std::isfinite(v)) m_diag.fail(key, "must be a finite number, got " + formatNumber(v));
    const bool ok = (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
    if (!ok)
      m_diag.fail(key, "must be in " + interval(lo, hi, loOpen, hiOpen) + (unit.empty() ? "" : " " + unit) + ", got " +
                           formatNumber(v));
  }
  /// (lo, hi]: the common "positive, at most hi".
  void positive(const std::string& key, double v, double hi, const std::string& unit = {}) const {
    range(key, v, 0.0, hi, true, false, unit);
  }
  void host(const std::string& key, const std::string& v) const {
    if (v.empty()) fail(key, "must not be empty");
    if (v.find_first_of(" \t\r\n") != std::string::npos)
      fail(key, "must be a host name or IP address without spaces, got \"" + v + "\"");
  }
  void intRange(const std::string& key, int v, int lo, int hi) const {
    if (v < lo || v > hi)
      m_diag.fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
  void rotation(const std::string& key, const Eigen::Matrix3d& R) const {
    const double err = orthonormalityError(R);
    if (!std::isfinite(err) || err > kRotationTolerance)
      m_diag.fail(key, "is not orthonormal: R^T R differs from the identity by up to " + formatNumber(err) +
                           " (tolerance " + formatNumber(kRotationTolerance) + ")");
    if (R.determinant() < 0)
      m_diag.fail(key, "is a reflection (determinant " + formatNumber(R.determinant()) + "), not a rotation");
  }
  void translation(const std::string& key, const Eigen::Vector3d& t, double maxNorm) const {
    if (!t.allFinite()) m_diag.fail(key, "must be finite");
    if (t.norm() > maxNorm)
      m_diag.fail(key, "must be within " + formatNumber(maxNorm) + " m of the origin, is " + formatNumber(t.norm()) +
                           " m away");
  }
  void pose(const std::string& prefix, const Pose& T, double maxNorm) const {
    translation(prefix + ".translation_m", T.translation(), maxNorm);
    rotation(prefix + ".rotation", T.linear());
  }
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const { m_diag.fail(key, reason); }

 private:
  const Diagnostics& m_diag;
};

void validateImpl(const CellConfig& c, const Diagnostics& diag) {
  const Checker ck(diag);

  // robot
  const RobotConfig& robot = c.robot;
  ck.host("robot.host", robot.host);
  const std::pair<const char*, int> ports[] = {{"robot.ports.dashboard", robot.ports.dashboard},
                                               {"robot.ports.primary", robot.ports.primary},
                                               {"robot.ports.secondary", robot.ports.secondary},
                                               {"robot.ports.rtde", robot.ports.rtde}};
  for (std::size_t i = 0; i < std::size(ports); ++i) {
    ck.intRange(ports[i].first, ports[i].second, 1, kMaxPort);
    for (std::size_t j = 0; j < i; ++j)
      if (ports[i].second == ports[j].second)
        ck.fail(ports[i].first, "must differ from " + std::string(ports[j].first) + " (both are " +
                                    std::to_string(ports[i].second) + ")");
  }
  const double rate = controlRateHz(robot.controller);
  ck.range("robot.rtde_frequency_hz", robot.rtdeFrequency, 0.0, rate, true, false,
           std::string("Hz for a ") + toString(robot.controller) + " controller");
  ck.range("robot.rtde_watchdog_min_frequency_hz", robot.rtdeWatchdogMinFrequency, 0.0, robot.rtdeFrequency, true,
           false, "Hz (at most robot.rtde_frequency_hz)");
  ck.positive("robot.max_tool_speed_near_face_m_per_s", robot.maxToolSpeedNearFace, 0.25, "m/s");
  ck.intRange("robot.realtime_priority", robot.realtimePriority, 0, 99);

  // end-effector
  const EndEffectorConfig& ee = c.endEffector;
  ck.pose("end_effector.camera", ee.T_E_C, 0.5);
  ck.pose("end_effector.laser", ee.T_E_L, 0.5);
  for (std::size_t i = 0; i < ee.tof.size(); ++i) {
    const TofSensorConfig& s = ee.tof[i];
    const std::string k = indexed("end_effector.tof", i);
    if (s.device.empty()) ck.fail(k + ".device", "must be \"sim\" or a serial device path, got \"\"");
    ck.translation(k + ".position_m", s.position, 0.5);
    if (!s.direction.allFinite() || std::abs(s.direction.norm() - 1.0) > kRotationTolerance)
      ck.fail(k + ".direction", "must be a unit vector, has length " + formatNumber(s.direction.norm()));
    ck.range(k + ".range_min_m", s.rangeMin, 0.0, 10.0, false, false, "m");
    ck.range(k + ".range_max_m", s.rangeMax, s.rangeMin, 10.0, true, false, "m (above range_min_m)");
  }

  // camera
  const CameraConfig& cam = c.camera;
  ck.intRange("camera.intrinsics.width", cam.intrinsics.width, 1, kMaxImageSize);
  ck.intRange("camera.intrinsics.height", cam.intrinsics.height, 1, kMaxImageSize);
  ck.positive("camera.intrinsics.fx", cam.intrinsics.fx, 5000.0);
  ck.positive("camera.intrinsics.fy", cam.intrinsics.fy, 5000.0);
  ck.range("camera.intrinsics.cx", cam.intrinsics.cx, 0.0, cam.intrinsics.width, false, false, "(0 to width)");
  ck.range("camera.intrinsics.cy", cam.intrinsics.cy, 0.0, cam.intrinsics.height, false, false, "(0 to height)");
  ck.positive("camera.depth_min_m", cam.depthMin, 10.0, "m");
  ck.range("camera.depth_max_m", cam.depthMax, cam.depthMin, 10.0, true, false, "m (above depth_min_m)");
  ck.positive("camera.depth_scale_m", cam.depthScale, 0.1, "m");
  ck.positive("camera.frame_rate_hz", cam.frameRate, 120.0, "Hz");
  if (cam.backend.kind == CameraBackend::Kind::Recording && cam.backend.recordingDir.empty())
    ck.fail("camera.backend", "\"recording:\" needs a directory, e.g. \"recording:/data/session1\"");

  // laser
  const LaserLimits& lim = c.laser.limits;
  ck.host("laser.control_host", c.laser.controlHost);
  ck.intRange("laser.control_port", c.laser.controlPort, 1, kMaxPort);
  ck.positive("laser.limits.min_spot_diameter_m", lim.minSpotDiameter, 0.05, "m");
  ck.range("laser.limits.max_spot_diameter_m", lim.maxSpotDiameter, lim.minSpotDiameter, 0.05, false, false,
           "m (min_spot_diameter_m to 0.05)");
  ck.positive("laser.limits.min_pulse_energy_j", lim.minPulseEnergy, 10.0, "J");
  ck.range("laser.limits.max_pulse_energy_j", lim.maxPulseEnergy, lim.minPulseEnergy, 10.0, false, false,
           "J (min_pulse_energy_j to 10)");
  ck.positive("laser.limits.min_repetition_rate_hz", lim.minRepetitionRate, 100.0, "Hz");
  ck.range("laser.limits.max_repetition_rate_hz", lim.maxRepetitionRate, lim.minRepetitionRate, 100.0, false, false,
           "Hz (min_repetition_rate_hz to 100)");
  ck.positive("laser.limits.max_fluence_j_per_cm2", lim.maxFluenceJPerCm2, 100.0, "J/cm^2");
  const LaserParams& def = c.laser.defaults;
  ck.range("laser.defaults.spot_diameter_m", def.spotDiameter, lim.minSpotDiameter, lim.maxSpotDiameter, false, false,
           "m (laser.limits)");
  ck.range("laser.defaults.pulse_energy_j", def.pulseEnergy, lim.minPulseEnergy, lim.maxPulseEnergy, false, false,
           "J (laser.limits)");
  ck.range("laser.defaults.repetition_rate_hz", def.repetitionRate, lim.minRepetitionRate, lim.maxRepetitionRate, false,
           false, "Hz (laser.limits)");
  if (auto ok = validate(def, lim); !ok) ck.fail("laser.defaults", ok.error().message);
  if (c.laser.trigger.kind == LaserTrigger::Kind::RobotDigitalOutput)
    ck.intRange("laser.trigger", c.laser.trigger.digitalOutput, 0, 7);

  // safety
  const SafetyConfig& s = c.safety;
  ck.positive("safety.danger_distance_m", s.dangerDistance, 0.5, "m");
  ck.range("safety.operation_min_m", s.operationMin, s.dangerDistance, 0.5, false, false,
           "m (danger_distance_m to 0.5)");
  ck.range("safety.operation_max_m", s.operationMax, s.operationMin, 0.5, true, false, "m (above operation_min_m)");
  ck.range("safety.free_distance_m", s.freeDistance, s.operationMax, 2.0, false, false, "m (operation_max_m to 2)");
  ck.range("safety.standoff_m", s.standoff, 0.0, 0.05, false, false, "m");
  ck.positive("safety.head_translation_tolerance_m", s.headTranslationTolerance, 0.02, "m");
  ck.positive("safety.head_rotation_tolerance_rad", s.headRotationTolerance, 0.35, "rad");
  ck.positive("safety.max_age.camera_s", s.maxCameraAge, 2.0, "s");
  ck.positive("safety.max_age.tof_s", s.maxTofAge, 2.0, "s");
  ck.positive("safety.max_age.robot_state_s", s.maxRobotStateAge, 1.0, "s");
  if (s.maxCameraAge < 1.0 / cam.frameRate)
    ck.fail("safety.max_age.camera_s", "must be at least one camera frame period (1 / camera.frame_rate_hz = " +
                                           formatNumber(1.0 / cam.frameRate) + " s), got " +
                                           formatNumber(s.maxCameraAge));
  if (s.maxRobotStateAge < 1.0 / robot.rtdeFrequency)
    ck.fail("safety.max_age.robot_state_s", "must be at least one RTDE period (1 / robot.rtde_frequency_hz = " +
                                                formatNumber(1.0 / robot.rtdeFrequency) + " s), got " +
                                                formatNumber(s.maxRobotStateAge));

  // safety against the sensors: the zones must be measurable, and at the standoff over a flat skin facing
  // the beam every sensor must read inside the operation zone (otherwise the laser could never fire).
  const Eigen::Vector3d beam = ee.T_E_L.linear().col(2);
  const Eigen::Vector3d skinPoint = ee.T_E_L.translation() + s.standoff * beam;
  for (std::size_t i = 0; i < ee.tof.size(); ++i) {
    const TofSensorConfig& tof = ee.tof[i];
    const std::string k = indexed("end_effector.tof", i);
    if (s.dangerDistance < tof.rangeMin)
      ck.fail("safety.danger_distance_m", "must be at least " + k + ".range_min_m (" + formatNumber(tof.rangeMin) +
                                              " m): the sensor cannot measure closer, got " +
                                              formatNumber(s.dangerDistance));
    if (s.freeDistance > tof.rangeMax)
      ck.fail("safety.free_distance_m", "must be at most " + k + ".range_max_m (" + formatNumber(tof.rangeMax) +
                                            " m): the sensor cannot measure farther, got " +
                                            formatNumber(s.freeDistance));
    const double cosine = tof.direction.dot(beam);
    if (cosine < 0.5)
      ck.fail(k + ".direction",
              "must point towards the skin: within 60 degrees of the laser beam (z of "
              "end_effector.laser), is " +
                  formatNumber(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / std::numbers::pi) + " degrees off");
    const double reading = (skinPoint - tof.position).dot(beam) / cosine;
    if (reading < s.operationMin || reading > s.operationMax)
      ck.fail(k, "reads " + formatNumber(reading) +
                     " m on a flat skin at the standoff (safety.standoff_m), outside "
                     "the operation zone [safety.operation_min_m, safety.operation_max_m] = " +
                     interval(s.operationMin, s.operationMax, false, false) + " m: the laser could never fire");
  }

  // scan
  const ScanConfig& scan = c.scan;
  for (std::size_t i = 0; i < scan.startJoints.size(); ++i)
    ck.range("scan.start_joints_rad[" + std::to_string(i) + "]", scan.startJoints[i], -2 * std::numbers::pi,
             2 * std::numbers::pi, false, false, "rad (the UR5's joint range)");
  ck.intRange("scan.viewpoints", scan.viewpoints, 1, 9);
  ck.range("scan.angle_rad", scan.angle, 0.0, std::numbers::pi / 4, true, false, "rad (45 degrees)");
  ck.range("scan.distance_m", scan.distance, cam.depthMin, cam.depthMax, false, false,
           "m (the camera's depth range, camera.depth_min_m .. depth_max_m)");
  ck.positive("scan.joint_speed_rad_s", scan.jointSpeed, std::numbers::pi, "rad/s");
  ck.positive("scan.joint_acceleration_rad_s2", scan.jointAcceleration, 15.0, "rad/s^2");

  // simulated cell
  const SimCellConfig& sim = c.sim;
  if (sim.headMesh.empty()) ck.fail("sim.head_mesh", "must be \"builtin\" or a mesh file path, got \"\"");
  ck.rotation("sim.head_pose.rotation", sim.T_B_H.linear());
  const Eigen::Vector3d head = sim.T_B_H.translation();
  if (!head.allFinite()) ck.fail("sim.head_pose.translation_m", "must be finite");
  if (head.norm() < 0.2 || head.norm() > 1.0)
    ck.fail("sim.head_pose.translation_m",
            "must be 0.2 to 1 m from the robot base (the UR5 reaches 0.85 m plus the "
            "tool), is " +
                formatNumber(head.norm()) + " m away");
  ck.intRange("sim.port_offset", sim.portOffset, 0, kMaxPortOffset);
  for (const auto& [key, port] : ports)
    if (port + sim.portOffset > kMaxPort)
      ck.fail("sim.port_offset",
              std::string(key) + " + port_offset = " + std::to_string(port + sim.portOffset) + " exceeds 65535");
  if (c.laser.controlPort + sim.portOffset > kMaxPort)
    ck.fail("sim.port_offset", "laser.control_port + port_offset = " +
                                   std::to_string(c.laser.controlPort + sim.portOffset) + " exceeds 65535");
}

}  // namespace

bool operator==(const CellConfig& a, const CellConfig& b) {
  return sameRobot(a.robot, b.robot) && sameEndEffector(a.endEffector, b.endEffector) &&
         sameCamera(a.camera, b.camera) && sameLaser(a.laser, b.laser) && sameSafety(a.safety, b.safety) &&
         sameScan(a.scan, b.scan) && sameSim(a.sim, b.sim);
}

Expected<void> validate(const CellConfig& config) {
  try {
    validateImpl(config, Diagnostics(""));
  } catch (const ConfigError& e) {
    return makeError(e.code, e.message);
  }
  return {};
}

Expected<CellConfig> parseCellConfig(std::string_view tomlText, const std::string& sourceName,
                                     const std::filesystem::path& baseDir) {
  toml::table root;
  try {
    root = toml::parse(tomlText, std::string_view(sourceName));
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    return makeError(ErrorCode::FileCorrupt, sourceName + ":" + std::to_string(begin.line) + ":" +
                                                 std::to_string(begin.column) +
                                                 ": TOML syntax error: " + std::string(e.description()));
  }
  Diagnostics diag(sourceName);
  Reader rd(diag);
  CellConfig config = defaultCellConfig();
  try {
    rd.checkKeys(root, "", {"version", "robot", "end_effector", "camera", "laser", "safety", "scan", "sim"});
    int version = 1;
    rd.integer(root, "", "version", version, INT_MIN, INT_MAX);
    if (version != 1)
      diag.fail("version", "unsupported format version " + std::to_string(version) + "; this program reads version 1");
    readRobot(rd, root, config.robot);
    readEndEffector(rd, root, config.endEffector);
    readCamera(rd, root, config.camera, baseDir);
    readLaser(rd, root, config.laser);
    readSafety(rd, root, config.safety);
    readScan(rd, root, config.scan);
    readSim(rd, root, config.sim, baseDir);
    validateImpl(config, diag);
  } catch (const ConfigError& e) {
    return makeError(e.code, e.message);
  }
  return config;
}

Expected<CellConfig> loadCellConfig(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return makeError(ErrorCode::FileNotFound, path.string() + ": no such file");
  if (std::filesystem::is_directory(status))
    return makeError(ErrorCode::Io, path.string() + ": is a directory, not a configuration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(ErrorCode::Io, path.string() + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return makeError(ErrorCode::Io, path.string() + ": read failed");
  return parseCellConfig(text.str(), path.string(), path.parent_path());
}

std::string toToml(const CellConfig& c) {
  std::ostringstream o;
  const auto f = [](double v) { return tomlFloat(v); };
  o << "# SkinLaser cell configuration (format reference: docs/config.md).\n"
       "# Units are SI and every key with a unit says it: _m metres, _rad radians, _s seconds, _hz hertz,\n"
       "# _j joules, _m_per_s metres per second; the one exception is max_fluence_j_per_cm2 (J/cm^2).\n"
       "# Intrinsics are in pixels. Every key is optional: a missing key keeps the value shown here.\n"
       "version = 1\n";

  const RobotConfig& r = c.robot;
  o << "\n[robot]\n"
    << "host = " << tomlString(r.host) << "\n"
    << "controller = " << tomlString(toString(r.controller)) << "  # \"cb3\" (125 Hz) or \"e-series\" (500 Hz)\n"
    << "rtde_frequency_hz = " << f(r.rtdeFrequency) << "  # (0, controller rate]; default: the controller rate\n"
    << "rtde_watchdog_min_frequency_hz = " << f(r.rtdeWatchdogMinFrequency)
    << "  # robot stops if our RTDE input is slower; (0, rtde_frequency_hz]\n"
    << "max_tool_speed_near_face_m_per_s = " << f(r.maxToolSpeedNearFace)
    << "  # within safety.free_distance_m of the skin; (0, 0.25]\n"
    << "realtime_priority = " << r.realtimePriority
    << "  # SCHED_FIFO priority of the RTDE keepalive and reader threads, [1, 99]; 0 = normal scheduling\n"
    << "\n[robot.ports]  # TCP ports on robot.host, [1, 65535], all different\n"
    << "dashboard = " << r.ports.dashboard << "\n"
    << "primary = " << r.ports.primary << "\n"
    << "secondary = " << r.ports.secondary << "\n"
    << "rtde = " << r.ports.rtde << "\n";

  const EndEffectorConfig& ee = c.endEffector;
  o << "\n# Poses are in the end-effector (tool flange) frame E: translation_m is the child frame's origin,\n"
       "# rotation the 3x3 matrix R_E_child written as 3 rows (its columns are the child's axes in E); it must\n"
       "# be orthonormal within 1e-6 with determinant +1.\n"
       "[end_effector.camera]  # T_E_C, hand-eye calibration; C: x right, y down, z optical axis\n"
    << "translation_m = " << tomlVector(ee.T_E_C.translation()) << "\n"
    << "rotation = " << tomlMatrix(ee.T_E_C.linear()) << "\n"
    << "\n[end_effector.laser]  # T_E_L, laser TCP: origin at the focal point, z along the beam\n"
    << "translation_m = " << tomlVector(ee.T_E_L.translation()) << "\n"
    << "rotation = " << tomlMatrix(ee.T_E_L.linear()) << "\n";
  for (const TofSensorConfig& s : ee.tof) {
    o << "\n[[end_effector.tof]]  # exactly three TOF10120 distance sensors\n"
      << "device = " << tomlString(s.device) << "  # \"sim\" or a serial device, e.g. \"/dev/ttyUSB0\"\n"
      << "position_m = " << tomlVector(s.position) << "  # in E\n"
      << "direction = " << tomlVector(s.direction) << "  # measuring direction in E, normalised on reading\n"
      << "range_min_m = " << f(s.rangeMin) << "\n"
      << "range_max_m = " << f(s.rangeMax) << "\n";
  }

  const CameraConfig& cam = c.camera;
  o << "\n[camera]\n"
    << "backend = " << tomlString(toString(cam.backend)) << "  # \"sim\", \"recording:<dir>\" or \"openni2\"\n"
    << "frame_rate_hz = " << f(cam.frameRate) << "  # (0, 120]\n"
    << "depth_min_m = " << f(cam.depthMin) << "  # valid depth range\n"
    << "depth_max_m = " << f(cam.depthMax) << "\n"
    << "depth_scale_m = " << f(cam.depthScale) << "  # metres per raw depth unit\n"
    << "\n[camera.intrinsics]  # pixels; width, height integers in [1, 4096]; fx, fy in (0, 5000]\n"
    << "width = " << cam.intrinsics.width << "\n"
    << "height = " << cam.intrinsics.height << "\n"
    << "fx = " << f(cam.intrinsics.fx) << "\n"
    << "fy = " << f(cam.intrinsics.fy) << "\n"
    << "cx = " << f(cam.intrinsics.cx) << "  # [0, width]\n"
    << "cy = " << f(cam.intrinsics.cy) << "  # [0, height]\n";

  const LaserConfig& l = c.laser;
  o << "\n[laser]\n"
    << "trigger = " << tomlString(toString(l.trigger)) << "  # \"sim\" or \"robot-digital-output:<n>\", n in 0..7\n"
    << "control_host = " << tomlString(l.controlHost) << "  # the laser's remote-control interface (its state)\n"
    << "control_port = " << l.controlPort << "  # [1, 65535]\n"
    << "\n[laser.limits]\n"
    << "min_spot_diameter_m = " << f(l.limits.minSpotDiameter) << "\n"
    << "max_spot_diameter_m = " << f(l.limits.maxSpotDiameter) << "\n"
    << "min_pulse_energy_j = " << f(l.limits.minPulseEnergy) << "\n"
    << "max_pulse_energy_j = " << f(l.limits.maxPulseEnergy) << "\n"
    << "min_repetition_rate_hz = " << f(l.limits.minRepetitionRate) << "\n"
    << "max_repetition_rate_hz = " << f(l.limits.maxRepetitionRate) << "\n"
    << "max_fluence_j_per_cm2 = " << f(l.limits.maxFluenceJPerCm2) << "  # J/cm^2, the only non-SI unit\n"
    << "\n[laser.defaults]  # a new session's parameters; fluence is derived (energy / spot area)\n"
    << "spot_diameter_m = " << f(l.defaults.spotDiameter) << "\n"
    << "pulse_energy_j = " << f(l.defaults.pulseEnergy) << "\n"
    << "repetition_rate_hz = " << f(l.defaults.repetitionRate) << "\n";

  const SafetyConfig& s = c.safety;
  o << "\n# Zone distances are TOF readings (sensor to skin); the smallest of the three decides.\n"
       "[safety]\n"
    << "danger_distance_m = " << f(s.dangerDistance) << "  # l_min: closer is the danger zone (stop, retract)\n"
    << "operation_min_m = " << f(s.operationMin) << "  # the laser may fire only inside the operation zone\n"
    << "operation_max_m = " << f(s.operationMax) << "\n"
    << "free_distance_m = " << f(s.freeDistance) << "  # farther is the free zone (normal speed)\n"
    << "standoff_m = " << f(s.standoff) << "  # focal point above the skin along the normal when firing\n"
    << "head_translation_tolerance_m = " << f(s.headTranslationTolerance) << "  # head motion that pauses\n"
    << "head_rotation_tolerance_rad = " << f(s.headRotationTolerance) << "  # " << degrees(s.headRotationTolerance)
    << " degrees\n"
    << "\n[safety.max_age]  # data older than this is stale: the laser is inhibited and the robot stops\n"
    << "camera_s = " << f(s.maxCameraAge) << "\n"
    << "tof_s = " << f(s.maxTofAge) << "\n"
    << "robot_state_s = " << f(s.maxRobotStateAge) << "\n";

  const ScanConfig& scan = c.scan;
  std::string joints = "[";
  for (std::size_t i = 0; i < scan.startJoints.size(); ++i) joints += (i ? ", " : "") + tomlFloat(scan.startJoints[i]);
  o << "\n[scan]  # the viewpoints around the face (paper section III-A)\n"
    << "start_joints_rad = " << joints << "]  # where the camera sees the face from the front\n"
    << "viewpoints = " << scan.viewpoints << "  # N_v, the frontal one included, [1, 9]\n"
    << "angle_rad = " << f(scan.angle) << "  # phi, " << degrees(scan.angle) << " degrees, at most 45\n"
    << "distance_m = " << f(scan.distance) << "  # d_min, camera to face, inside the depth range\n"
    << "joint_speed_rad_s = " << f(scan.jointSpeed) << "\n"
    << "joint_acceleration_rad_s2 = " << f(scan.jointAcceleration) << "\n";

  const SimCellConfig& sim = c.sim;
  o << "\n[sim]  # the simulated cell\n"
    << "head_mesh = " << tomlString(sim.headMesh) << "  # \"builtin\" or a mesh file\n"
    << "port_offset = " << sim.portOffset << "  # added to the robot ports by the simulator, [0, 30000]\n"
    << "\n[sim.head_pose]  # T_B_H: the head (its mesh frame H) in the robot base frame B\n"
    << "translation_m = " << tomlVector(sim.T_B_H.translation()) << "\n"
    << "rotation = " << tomlMatrix(sim.T_B_H.linear()) << "\n";
  return o.str();
}

}  // namespace skinlaser
