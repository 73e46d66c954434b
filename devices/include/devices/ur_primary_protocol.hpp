#pragma once
// UR primary/secondary interface (ports 30001/30002) binary stream: package types, the sub-packages this
// project reads, and their big-endian encoding. Layouts follow URCL's parsers (src/primary/**,
// include/ur_client_library/primary/**) for CB3 software 3.5+ and e-Series 5.x, which share them:
//   package          = int32 length (whole package, header included) + int8 type + payload
//   ROBOT_STATE (16) = sequence of sub-packages: uint32 length (sub-package, header included) + uint8 type
//   ROBOT_MESSAGE (20) = uint64 timestamp + int8 source + uint8 message type + message payload
// Decoding skips unknown package types, unknown sub-packages and unknown message types, tolerates extra
// bytes at the end of a known sub-package (newer software appends fields), and rejects anything whose
// lengths do not add up or that is too short for the fields it must carry.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "pipeline/error.hpp"

namespace skinlaser::devices::ur {

enum class PackageType : std::int8_t {
  Disconnect = -1,
  ModbusInfo = 5,
  RobotState = 16,
  RobotMessage = 20,
  HmcMessage = 22,
  SafetySetupBroadcast = 23,
  SafetyComplianceTolerances = 24,
  ProgramStateMessage = 25,
};

enum class RobotStateType : std::uint8_t {
  RobotModeData = 0,
  JointData = 1,
  ToolData = 2,
  MasterboardData = 3,
  CartesianInfo = 4,
  KinematicsInfo = 5,
  ConfigurationData = 6,
  ForceModeData = 7,
  AdditionalInfo = 8,
  CalibrationData = 9,
  SafetyData = 10,
  ToolCommInfo = 11,
  ToolModeInfo = 12,
};

enum class RobotMessageType : std::uint8_t {
  Text = 0,
  ProgramLabel = 1,
  Popup = 2,
  Version = 3,
  SafetyMode = 5,
  ErrorCode = 6,
  Key = 7,
  RequestValue = 9,
  RuntimeException = 10,
};

/// Robot modes with UR's numbers (URCL ur/datatypes.h, RTDE guide).
enum class RobotMode : std::int8_t {
  NoController = -1,
  Disconnected = 0,
  ConfirmSafety = 1,
  Booting = 2,
  PowerOff = 3,
  PowerOn = 4,
  Idle = 5,
  Backdrive = 6,
  Running = 7,
  UpdatingFirmware = 8,
};

/// Safety modes with UR's numbers; the dashboard's safetystatus uses the same names.
enum class SafetyMode : std::uint8_t {
  Normal = 1,
  Reduced = 2,
  ProtectiveStop = 3,
  Recovery = 4,
  SafeguardStop = 5,
  SystemEmergencyStop = 6,
  RobotEmergencyStop = 7,
  Violation = 8,
  Fault = 9,
  ValidateJointId = 10,
  UndefinedSafetyMode = 11,
  AutomaticModeSafeguardStop = 12,
  SystemThreePositionEnablingStop = 13,
};

/// RTDE runtime_state (UR's numbering).
enum class RuntimeState : std::uint32_t {
  Stopping = 0,
  Stopped = 1,
  Playing = 2,
  Pausing = 3,
  Paused = 4,
  Resuming = 5
};

/// UR's spelling, e.g. "RUNNING", "POWER_OFF" (as the dashboard prints it); "UNKNOWN" otherwise.
const char* toString(RobotMode mode);
const char* toString(SafetyMode mode);
const char* toString(RuntimeState state);
std::optional<RobotMode> parseRobotMode(std::string_view name);
std::optional<SafetyMode> parseSafetyMode(std::string_view name);

// Joint modes in JOINT_DATA (URCL/ur_modern_driver joint_mode values).
inline constexpr std::uint8_t kJointModePowerOff = 239;
inline constexpr std::uint8_t kJointModeBooting = 247;
inline constexpr std::uint8_t kJointModeRunning = 253;
inline constexpr std::uint8_t kJointModeIdle = 255;

/// ROBOT_MODE_DATA (sub-package 0): 46 bytes on 3.2-3.4, 47 on 3.5+ and 5.x (one reserved byte at the end,
/// which the encoder writes as 0).
struct RobotModeData {
  std::uint64_t timestamp = 0;  ///< controller clock; this project's simulator writes microseconds
  bool realRobotConnected = false;
  bool realRobotEnabled = false;
  bool robotPowerOn = false;
  bool emergencyStopped = false;
  bool protectiveStopped = false;
  bool programRunning = false;
  bool programPaused = false;
  RobotMode robotMode = RobotMode::PowerOff;
  std::uint8_t controlMode = 0;  ///< 0 position, 1 teach, 2 force, 3 torque
  double targetSpeedFraction = 0;
  double speedScaling = 0;
  double targetSpeedFractionLimit = 0;
};

/// JOINT_DATA (sub-package 1): per joint q_actual, q_target, qd_actual (double), I_actual, V_actual,
/// T_motor, T_micro (float) and joint_mode (uint8): 5 + 6 * 41 = 251 bytes.
struct JointData {
  std::array<double, 6> qActual{}, qTarget{}, qdActual{};
  std::array<float, 6> current{}, voltage{}, motorTemperature{}, microTemperature{};
  std::array<std::uint8_t, 6> jointMode{};
};

/// CARTESIAN_INFO (sub-package 4): TCP pose [x y z rx ry rz] (URCL calls it flange_coordinates) and the
/// TCP offset in the flange frame: 5 + 96 = 101 bytes. Software 3.x/5.x may append fields (ignored).
struct CartesianInfo {
  std::array<double, 6> tcpPose{};
  std::array<double, 6> tcpOffset{};
};

/// KINEMATICS_INFO (sub-package 5): uint32 checksum[6], double dh_theta[6], dh_a[6], dh_d[6], dh_alpha[6],
/// uint32 calibration_status: 5 + 24 + 192 + 4 = 225 bytes.
struct KinematicsInfo {
  std::array<std::uint32_t, 6> checksum{};
  std::array<double, 6> dhTheta{}, dhA{}, dhD{}, dhAlpha{};
  std::uint32_t calibrationStatus = 0;
};

/// One ROBOT_STATE package: the sub-packages it carried (known ones decoded, others only listed).
struct RobotState {
  std::optional<RobotModeData> robotMode;
  std::optional<JointData> joints;
  std::optional<CartesianInfo> cartesian;
  std::optional<KinematicsInfo> kinematics;
  std::vector<std::uint8_t> skippedSubPackages;  ///< types of sub-packages not decoded (decode only)
};

/// VERSION message: int8 name length, name, uint8 major, uint8 minor, int32 bugfix (URCL: svn_version),
/// int32 build, build date = remainder.
struct VersionMessage {
  std::string projectName = "URControl";
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::int32_t bugfix = 0;
  std::int32_t build = 0;
  std::string buildDate;
};

struct TextMessage {
  std::string text;  ///< remainder of the package
};

/// ERROR_CODE message: int32 code, int32 argument, int32 report level (0 debug, 1 info, 2 warning,
/// 3 violation, 4 fault), uint8 data type, uint32 data, text = remainder.
struct ErrorCodeMessage {
  std::int32_t code = 0;
  std::int32_t argument = 0;
  std::int32_t reportLevel = 0;
  std::uint8_t dataType = 0;
  std::uint32_t data = 0;
  std::string text;
};

/// RUNTIME_EXCEPTION message: int32 line, int32 column, text = remainder.
struct RuntimeExceptionMessage {
  std::int32_t line = 0;
  std::int32_t column = 0;
  std::string text;
};

/// SAFETY_MODE message: int32 code, int32 argument, uint8 safety mode, uint32 report data type, then a
/// 4-byte report datum (uint32, int32 when the type is 2, float when it is 3; kept here as raw bits).
struct SafetyModeMessage {
  std::int32_t code = 0;
  std::int32_t argument = 0;
  SafetyMode mode = SafetyMode::Normal;
  std::uint32_t reportDataType = 0;
  std::uint32_t reportData = 0;
};

/// A message type this project does not decode (its payload is kept).
struct OtherMessage {
  std::uint8_t type = 0;
  std::vector<std::uint8_t> payload;
};

using MessageBody = std::variant<VersionMessage, TextMessage, ErrorCodeMessage, RuntimeExceptionMessage,
                                 SafetyModeMessage, OtherMessage>;

struct RobotMessage {
  std::uint64_t timestamp = 0;
  std::int8_t source = -2;
  MessageBody body;
};

/// A package of a type this project does not decode (e.g. 25 PROGRAM_STATE_MESSAGE).
struct OtherPackage {
  std::int8_t type = 0;
  std::size_t size = 0;
};

using Package = std::variant<RobotState, RobotMessage, OtherPackage>;

inline constexpr std::size_t kPackageHeaderSize = 5;      ///< int32 length + int8 type
inline constexpr std::size_t kMaxPackageSize = 1u << 20;  ///< larger declared lengths are malformed
inline constexpr std::size_t kRobotModeDataSize = 47;     ///< as encoded (3.5+/5.x)
inline constexpr std::size_t kRobotModeDataMinSize = 46;  ///< decodable (3.2+)
inline constexpr std::size_t kJointDataSize = 251;
inline constexpr std::size_t kCartesianInfoSize = 101;
inline constexpr std::size_t kKinematicsInfoSize = 225;

/// Decodes exactly one package (`bytes` must hold the whole package and nothing else). Errors are
/// ErrorCode::FileCorrupt and name the package/sub-package and offset that did not fit.
Expected<Package> decodePackage(std::span<const std::uint8_t> bytes);

/// Encodes a ROBOT_STATE package with the sub-packages present in `state` (in type order).
std::vector<std::uint8_t> encodeRobotState(const RobotState& state);
/// Encodes a ROBOT_MESSAGE package (OtherMessage payloads are written as given).
std::vector<std::uint8_t> encodeRobotMessage(const RobotMessage& message);

/// Splits a byte stream into whole packages. Bytes are appended as they arrive; next() yields each
/// complete package in order, nothing while one is incomplete, and an error (after which the stream is
/// unusable) when a declared length is impossible.
class PackageFramer {
 public:
  void append(const std::uint8_t* data, std::size_t size);
  Expected<std::optional<std::vector<std::uint8_t>>> next();
  std::size_t buffered() const { return m_buffer.size() - m_offset; }

 private:
  std::vector<std::uint8_t> m_buffer;
  std::size_t m_offset = 0;
};

}  // namespace skinlaser::devices::ur
