#include "devices/ur_primary_protocol.hpp"

#include <string_view>

#include "ur_byte_codec.hpp"

namespace skinlaser::devices::ur {

using detail::ByteReader;

namespace {

struct RobotModeName {
  RobotMode mode;
  const char* name;
};
constexpr RobotModeName kRobotModeNames[] = {
    {RobotMode::NoController, "NO_CONTROLLER"},
    {RobotMode::Disconnected, "DISCONNECTED"},
    {RobotMode::ConfirmSafety, "CONFIRM_SAFETY"},
    {RobotMode::Booting, "BOOTING"},
    {RobotMode::PowerOff, "POWER_OFF"},
    {RobotMode::PowerOn, "POWER_ON"},
    {RobotMode::Idle, "IDLE"},
    {RobotMode::Backdrive, "BACKDRIVE"},
    {RobotMode::Running, "RUNNING"},
    {RobotMode::UpdatingFirmware, "UPDATING_FIRMWARE"},
};

struct SafetyModeName {
  SafetyMode mode;
  const char* name;
};
constexpr SafetyModeName kSafetyModeNames[] = {
    {SafetyMode::Normal, "NORMAL"},
    {SafetyMode::Reduced, "REDUCED"},
    {SafetyMode::ProtectiveStop, "PROTECTIVE_STOP"},
    {SafetyMode::Recovery, "RECOVERY"},
    {SafetyMode::SafeguardStop, "SAFEGUARD_STOP"},
    {SafetyMode::SystemEmergencyStop, "SYSTEM_EMERGENCY_STOP"},
    {SafetyMode::RobotEmergencyStop, "ROBOT_EMERGENCY_STOP"},
    {SafetyMode::Violation, "VIOLATION"},
    {SafetyMode::Fault, "FAULT"},
    {SafetyMode::ValidateJointId, "VALIDATE_JOINT_ID"},
    {SafetyMode::UndefinedSafetyMode, "UNDEFINED_SAFETY_MODE"},
    {SafetyMode::AutomaticModeSafeguardStop, "AUTOMATIC_MODE_SAFEGUARD_STOP"},
    {SafetyMode::SystemThreePositionEnablingStop, "SYSTEM_THREE_POSITION_ENABLING_STOP"},
};

tl::unexpected<Error> corrupt(const std::string& what) {
  return makeError(ErrorCode::FileCorrupt, what);
}

template <class T>
void readArray(ByteReader& r, std::array<T, 6>& a) {
  for (auto& v : a) {
    if constexpr (std::is_same_v<T, double>) {
      v = r.f64();
    } else if constexpr (std::is_same_v<T, float>) {
      v = r.f32();
    } else if constexpr (std::is_same_v<T, std::uint32_t>) {
      v = r.u32();
    } else {
      v = r.u8();
    }
  }
}

RobotModeData readRobotModeData(ByteReader& r) {
  RobotModeData d;
  d.timestamp = r.u64();
  d.realRobotConnected = r.boolean();
  d.realRobotEnabled = r.boolean();
  d.robotPowerOn = r.boolean();
  d.emergencyStopped = r.boolean();
  d.protectiveStopped = r.boolean();
  d.programRunning = r.boolean();
  d.programPaused = r.boolean();
  d.robotMode = static_cast<RobotMode>(r.i8());
  d.controlMode = r.u8();
  d.targetSpeedFraction = r.f64();
  d.speedScaling = r.f64();
  d.targetSpeedFractionLimit = r.f64();
  return d;
}

JointData readJointData(ByteReader& r) {
  JointData d;
  for (int i = 0; i < 6; ++i) {
    d.qActual[i] = r.f64();
    d.qTarget[i] = r.f64();
    d.qdActual[i] = r.f64();
    d.current[i] = r.f32();
    d.voltage[i] = r.f32();
    d.motorTemperature[i] = r.f32();
    d.microTemperature[i] = r.f32();
    d.jointMode[i] = r.u8();
  }
  return d;
}

Expected<RobotState> decodeRobotState(ByteReader& r) {
  RobotState state;
  while (r.remaining() > 0) {
    const std::size_t at = r.offset();
    if (r.remaining() < kPackageHeaderSize) {
      return corrupt("ROBOT_STATE: " + std::to_string(r.remaining()) + " trailing bytes at offset " +
                     std::to_string(at) + " are too few for a sub-package header");
    }
    const std::uint32_t size = r.u32();
    const auto type = r.u8();
    if (size < kPackageHeaderSize || size - kPackageHeaderSize > r.remaining()) {
      return corrupt("ROBOT_STATE: sub-package of type " + std::to_string(type) + " at offset " + std::to_string(at) +
                     " declares " + std::to_string(size) + " bytes but " +
                     std::to_string(r.remaining() + kPackageHeaderSize) + " remain");
    }
    const std::size_t bodySize = size - kPackageHeaderSize;
    std::vector<std::uint8_t> body(bodySize);
    for (auto& b : body) b = r.u8();
    ByteReader sub(body);
    auto tooShort = [&](std::size_t need, const char* name) {
      return corrupt(std::string("ROBOT_STATE: ") + name + " at offset " + std::to_string(at) + " has " +
                     std::to_string(size) + " bytes, needs at least " + std::to_string(need));
    };
    switch (static_cast<RobotStateType>(type)) {
      case RobotStateType::RobotModeData:
        if (size < kRobotModeDataMinSize) return tooShort(kRobotModeDataMinSize, "ROBOT_MODE_DATA");
        state.robotMode = readRobotModeData(sub);
        break;
      case RobotStateType::JointData:
        if (size < kJointDataSize) return tooShort(kJointDataSize, "JOINT_DATA");
        state.joints = readJointData(sub);
        break;
      case RobotStateType::CartesianInfo: {
        if (size < kCartesianInfoSize) return tooShort(kCartesianInfoSize, "CARTESIAN_INFO");
        CartesianInfo c;
        readArray(sub, c.tcpPose);
        readArray(sub, c.tcpOffset);
        state.cartesian = c;
        break;
      }
      case RobotStateType::KinematicsInfo: {
        if (size < kKinematicsInfoSize) return tooShort(kKinematicsInfoSize, "KINEMATICS_INFO");
        KinematicsInfo k;
        readArray(sub, k.checksum);
        readArray(sub, k.dhTheta);
        readArray(sub, k.dhA);
        readArray(sub, k.dhD);
        readArray(sub, k.dhAlpha);
        k.calibrationStatus = sub.u32();
        state.kinematics = k;
        break;
      }
      default:
        state.skippedSubPackages.push_back(type);
        break;
    }
  }
  return state;
}

Expected<RobotMessage> decodeRobotMessage(ByteReader& r) {
  RobotMessage m;
  m.timestamp = r.u64();
  m.source = r.i8();
  const auto type = r.u8();
  if (r.failed()) return corrupt("ROBOT_MESSAGE: header truncated (needs 15 bytes)");
  auto truncated = [&](const char* name, std::size_t need) {
    return corrupt(std::string("ROBOT_MESSAGE ") + name + ": payload truncated (needs at least " +
                   std::to_string(need) + " bytes after the message header)");
  };
  switch (static_cast<RobotMessageType>(type)) {
    case RobotMessageType::Version: {
      VersionMessage v;
      const std::int8_t nameLength = r.i8();
      if (r.failed()) return truncated("VERSION", 11);
      if (nameLength < 0) return corrupt("ROBOT_MESSAGE VERSION: negative project name length");
      v.projectName = r.text(static_cast<std::size_t>(nameLength));
      v.major = r.u8();
      v.minor = r.u8();
      v.bugfix = r.i32();
      v.build = r.i32();
      if (r.failed()) return truncated("VERSION", 11 + static_cast<std::size_t>(nameLength));
      v.buildDate = r.rest();
      m.body = v;
      break;
    }
    case RobotMessageType::Text:
      m.body = TextMessage{r.rest()};
      break;
    case RobotMessageType::ErrorCode: {
      ErrorCodeMessage e;
      e.code = r.i32();
      e.argument = r.i32();
      e.reportLevel = r.i32();
      e.dataType = r.u8();
      e.data = r.u32();
      if (r.failed()) return truncated("ERROR_CODE", 17);
      e.text = r.rest();
      m.body = e;
      break;
    }
    case RobotMessageType::RuntimeException: {
      RuntimeExceptionMessage e;
      e.line = r.i32();
      e.column = r.i32();
      if (r.failed()) return truncated("RUNTIME_EXCEPTION", 8);
      e.text = r.rest();
      m.body = e;
      break;
    }
    case RobotMessageType::SafetyMode: {
      SafetyModeMessage s;
      s.code = r.i32();
      s.argument = r.i32();
      s.mode = static_cast<SafetyMode>(r.u8());
      s.reportDataType = r.u32();
      s.reportData = r.u32();
      if (r.failed()) return truncated("SAFETY_MODE", 17);
      m.body = s;
      break;
    }
    default:
      m.body = OtherMessage{type, r.restBytes()};
      break;
  }
  return m;
}

}  // namespace

const char* toString(RobotMode mode) {
  for (const auto& n : kRobotModeNames) {
    if (n.mode == mode) return n.name;
  }
  return "UNKNOWN";
}

const char* toString(SafetyMode mode) {
  for (const auto& n : kSafetyModeNames) {
    if (n.mode == mode) return n.name;
  }
  return "UNKNOWN";
}

const char* toString(RuntimeState state) {
  switch (state) {
    case RuntimeState::Stopping:
      return "STOPPING";
    case RuntimeState::Stopped:
      return "STOPPED";
    case RuntimeState::Playing:
      return "PLAYING";
    case RuntimeState::Pausing:
      return "PAUSING";
    case RuntimeState::Paused:
      return "PAUSED";
    case RuntimeState::Resuming:
      return "RESUMING";
  }
  return "UNKNOWN";
}

std::optional<RobotMode> parseRobotMode(std::string_view name) {
  for (const auto& n : kRobotModeNames) {
    if (name == n.name) return n.mode;
  }
  return std::nullopt;
}

std::optional<SafetyMode> parseSafetyMode(std::string_view name) {
  for (const auto& n : kSafetyModeNames) {
    if (name == n.name) return n.mode;
  }
  return std::nullopt;
}

Expected<Package> decodePackage(std::span<const std::uint8_t> bytes) {
  ByteReader r(bytes);
  if (bytes.size() < kPackageHeaderSize) {
    return corrupt("primary package: " + std::to_string(bytes.size()) + " bytes are too few for a header");
  }
  const auto length = static_cast<std::int32_t>(r.u32());
  const auto type = r.i8();
  if (length < static_cast<std::int32_t>(kPackageHeaderSize) || static_cast<std::size_t>(length) != bytes.size()) {
    return corrupt("primary package of type " + std::to_string(type) + ": declared length " + std::to_string(length) +
                   " does not match its " + std::to_string(bytes.size()) + " bytes");
  }
  switch (static_cast<PackageType>(type)) {
    case PackageType::RobotState: {
      auto s = decodeRobotState(r);
      if (!s) return tl::unexpected(s.error());
      return Package{std::move(*s)};
    }
    case PackageType::RobotMessage: {
      auto m = decodeRobotMessage(r);
      if (!m) return tl::unexpected(m.error());
      return Package{std::move(*m)};
    }
    default:
      return Package{OtherPackage{type, bytes.size()}};
  }
}

void PackageFramer::append(const std::uint8_t* data, std::size_t size) {
  if (m_offset > 0 && m_offset == m_buffer.size()) {
    m_buffer.clear();
    m_offset = 0;
  }
  m_buffer.insert(m_buffer.end(), data, data + size);
}

Expected<std::optional<std::vector<std::uint8_t>>> PackageFramer::next() {
  if (buffered() < 4) return std::optional<std::vector<std::uint8_t>>{};
  ByteReader r(std::span<const std::uint8_t>(m_buffer).subspan(m_offset, 4));
  const auto length = static_cast<std::int32_t>(r.u32());
  if (length < static_cast<std::int32_t>(kPackageHeaderSize) || static_cast<std::size_t>(length) > kMaxPackageSize) {
    return corrupt("primary stream: impossible package length " + std::to_string(length));
  }
  const auto size = static_cast<std::size_t>(length);
  if (buffered() < size) return std::optional<std::vector<std::uint8_t>>{};
  const auto begin = m_buffer.begin() + static_cast<std::ptrdiff_t>(m_offset);
  std::vector<std::uint8_t> package(begin, begin + static_cast<std::ptrdiff_t>(size));
  m_offset += size;
  if (m_offset > 65536) {  // compact now and then so the buffer does not grow without bound
    m_buffer.erase(m_buffer.begin(), m_buffer.begin() + static_cast<std::ptrdiff_t>(m_offset));
    m_offset = 0;
  }
  return std::optional<std::vector<std::uint8_t>>{std::move(package)};
}

}  // namespace skinlaser::devices::ur
