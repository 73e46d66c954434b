#pragma once
// The treatment cell's configuration: robot connection, what is mounted on the end-effector (camera,
// laser focal point, distance sensors), camera, laser, safety thresholds and the simulated cell.
// One TOML file describes it all (format reference: docs/config.md). Every value is in SI units
// (metres, radians, seconds, hertz, joules) except the fluence limit, which is in J/cm^2 as its key
// says. The defaults below describe the simulated cell on 127.0.0.1, so the program runs without a file.
#include <array>
#include <filesystem>
#include <numbers>
#include <string>
#include <string_view>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/error.hpp"
#include "pipeline/laser_params.hpp"
#include "pipeline/transform.hpp"

namespace skinlaser {

/// UR controller generation; fixes the controller's (and RTDE's highest) update rate.
enum class ControllerGeneration {
  Cb3,      ///< CB3 controllers: 125 Hz
  ESeries,  ///< e-Series controllers: 500 Hz
};

/// 125 Hz for CB3, 500 Hz for e-Series.
double controlRateHz(ControllerGeneration generation);
/// "cb3" or "e-series" (the spelling used in the file).
const char* toString(ControllerGeneration generation);

struct RobotPorts {
  int dashboard = 29999;
  int primary = 30001;
  int secondary = 30002;
  int rtde = 30004;
};

struct RobotConfig {
  std::string host = "127.0.0.1";
  RobotPorts ports;
  ControllerGeneration controller = ControllerGeneration::ESeries;
  double rtdeFrequency = 500.0;            ///< Hz, RTDE output rate, (0, controlRateHz(controller)]
  double rtdeWatchdogMinFrequency = 10.0;  ///< Hz, the controller stops the robot below this input rate
  double maxToolSpeedNearFace = 0.05;      ///< m/s, limit of the tool speed inside the free-zone distance
  int realtimePriority = 80;               ///< SCHED_FIFO priority of the threads that feed the watchdog; 0 = normal
};

/// One TOF10120 distance sensor on the end-effector. It measures along `direction` from `position`.
struct TofSensorConfig {
  std::string device = "sim";                ///< serial device (e.g. "/dev/ttyUSB0") or "sim"
  Eigen::Vector3d position{0.0, 0.0, 0.0};   ///< m, in E
  Eigen::Vector3d direction{0.0, 0.0, 1.0};  ///< unit vector, in E
  double rangeMin = 0.10;                    ///< m, shortest distance the sensor reports
  double rangeMax = 1.80;                    ///< m, longest distance the sensor reports

  bool simulated() const { return device == "sim"; }
};

/// Everything mounted on the tool flange, expressed in the end-effector frame E.
struct EndEffectorConfig {
  /// Hand-eye calibration: the camera frame C (x right, y down, z optical axis) in E. Default: camera
  /// beside the handpiece, 7 cm off the tool axis, image x along E's y.
  Pose T_E_C = makePose((Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished(), {0.0, -0.07, 0.045});
  /// Laser tool centre point: origin at the focal point, z along the beam (towards the skin).
  Pose T_E_L = makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.175});
  /// Three sensors on a 35 mm radius ring around the handpiece, parallel to the beam, so that on a flat
  /// skin at the focal point each reads 0.125 m and the three spots span a plane.
  std::array<TofSensorConfig, 3> tof = {
      TofSensorConfig{.position = {0.0, 0.035, 0.05}},
      TofSensorConfig{.position = {-0.0303, -0.0175, 0.05}},
      TofSensorConfig{.position = {0.0303, -0.0175, 0.05}},
  };
};

struct CameraBackend {
  enum class Kind {
    Sim,        ///< "sim": rendered from the simulated cell
    Recording,  ///< "recording:<dir>": replays a recorded session from a directory
    OpenNi2,    ///< "openni2": a real Orbbec camera through OpenNI2
  };
  Kind kind = Kind::Sim;
  std::string recordingDir;  ///< only for Kind::Recording
};
/// "sim", "recording:<dir>" or "openni2".
std::string toString(const CameraBackend& backend);
/// Parses the backend spelling; the error says what is accepted.
Expected<CameraBackend> parseCameraBackend(std::string_view text);

struct CameraConfig {
  CameraIntrinsics intrinsics;  ///< of the depth-registered colour image, pixels
  double depthMin = 0.35;       ///< m, nearest valid depth (Astra Mini S)
  double depthMax = 1.0;        ///< m, farthest valid depth
  double depthScale = 0.001;    ///< m per raw depth unit (raw 16-bit depth * depthScale = metres)
  double frameRate = 30.0;      ///< Hz
  CameraBackend backend;
};

struct LaserTrigger {
  enum class Kind {
    Sim,                 ///< "sim": the simulated laser
    RobotDigitalOutput,  ///< "robot-digital-output:<n>": the UR controller's standard digital output n
  };
  Kind kind = Kind::Sim;
  int digitalOutput = 0;  ///< 0..7, only for Kind::RobotDigitalOutput
};
/// "sim" or "robot-digital-output:<n>".
std::string toString(const LaserTrigger& trigger);
Expected<LaserTrigger> parseLaserTrigger(std::string_view text);

struct LaserConfig {
  LaserLimits limits;
  LaserParams defaults;  ///< parameters a new session starts with; must pass validate(defaults, limits)
  LaserTrigger trigger;
  /// The laser's remote-control interface (docs/laser_protocol.md): its state and faults for the status bar.
  std::string controlHost = "127.0.0.1";
  int controlPort = 30200;
};

/// Distances are TOF readings (sensor to skin along the sensor's direction); the smallest of the three
/// readings decides the zone: below dangerDistance the danger zone (stop, retract, laser inhibited);
/// [operationMin, operationMax] the operation zone (the only band where the laser may fire); beyond
/// freeDistance the free zone (normal speed); elsewhere the robot moves at most at maxToolSpeedNearFace.
struct SafetyConfig {
  double dangerDistance = 0.105;  ///< m, l_min of the paper
  double operationMin = 0.11;     ///< m
  double operationMax = 0.14;     ///< m
  double freeDistance = 0.30;     ///< m
  /// m, distance along the outward skin normal from the target point to the laser focal point when a
  /// pulse fires; 0 puts the focal point on the skin.
  double standoff = 0.0;
  double headTranslationTolerance = 0.003;                        ///< m, head motion that pauses treatment
  double headRotationTolerance = 4.0 * std::numbers::pi / 180.0;  ///< rad (4 degrees)
  double maxCameraAge = 0.2;                                      ///< s, older camera frames are stale
  double maxTofAge = 0.1;                                         ///< s, older distance readings are stale
  double maxRobotStateAge = 0.02;                                 ///< s, older robot state (RTDE) is stale
};

struct SimCellConfig {
  std::string headMesh = "builtin";  ///< "builtin" or a mesh file (glTF/GLB, OBJ, PLY)
  /// Head (its mesh frame H) in the robot base B: a seated patient 0.7 m in front of the base (+x), face
  /// centre 0.3 m above the base plane, facing the robot (H: x patient's left, y up, z out of the face; the
  /// face frame F that the scan estimates from the eyes, face_pose.hpp, has x to the right eye and z into it).
  /// At 0.7 m the UR5 reaches every laser pose over the face and the scan viewpoints 0.35-0.45 m from it
  /// (nearer the base, the camera's flange would have to enter the cylinder around the base axis).
  Pose T_B_H = makePose((Eigen::Matrix3d() << 0, 0, -1, -1, 0, 0, 0, 1, 0).finished(), {0.7, 0.0, 0.3});
  /// Added to the four robot ports when the console runs or connects to the simulated cell, so that
  /// several simulated cells (e.g. parallel tests) can share one host. Ignored for a real robot.
  int portOffset = 0;
};

/// The scan (paper section III-A): where it starts and the viewpoints it plans around the face it finds.
struct ScanConfig {
  /// rad, the arm's joints where the camera sees the seated patient's face from the front (taught on the
  /// pendant in a clinic). Default: the camera 0.42 m in front of the simulated cell's head.
  std::array<double, 6> startJoints = {0.27746, -0.90184, 3.97222, -3.07038, -1.29333, 1.57080};
  int viewpoints = 7;                              ///< N_v, the frontal one included, [1, 9]
  double angle = 20.0 * std::numbers::pi / 180.0;  ///< rad, phi between viewpoints, (0, 45 deg]
  double distance = 0.40;                          ///< m, d_min, the camera's distance from the face
  double jointSpeed = 1.0;                         ///< rad/s of the moves between viewpoints
  double jointAcceleration = 1.5;                  ///< rad/s^2
};

struct CellConfig {
  RobotConfig robot;
  EndEffectorConfig endEffector;
  CameraConfig camera;
  LaserConfig laser;
  SafetyConfig safety;
  ScanConfig scan;
  SimCellConfig sim;
};

/// Exact (bitwise-value) equality, field by field.
bool operator==(const CellConfig& a, const CellConfig& b);

/// The simulated cell on 127.0.0.1 (the values above).
CellConfig defaultCellConfig();

/// Range and consistency checks of a configuration built in code (parsing runs the same checks). The
/// error names the dotted key of the offending value, as in the file, e.g. "camera.intrinsics.fx".
Expected<void> validate(const CellConfig& config);

/// Parses TOML text; `sourceName` is used in messages (a file path, or e.g. "<string>"). Relative
/// paths (sim.head_mesh, camera "recording:<dir>") are resolved against `baseDir` unless it is empty.
/// Missing keys keep their defaults; unknown keys, wrong types and out-of-range values are errors
/// whose message reads "<source>[:line:column]: <dotted.key>: <reason>".
Expected<CellConfig> parseCellConfig(std::string_view tomlText, const std::string& sourceName = "<string>",
                                     const std::filesystem::path& baseDir = {});

/// Reads and parses a file; relative paths inside are resolved against the file's directory.
Expected<CellConfig> loadCellConfig(const std::filesystem::path& path);

/// The whole configuration as commented TOML; parseCellConfig(toToml(c)) == c for every valid c.
std::string toToml(const CellConfig& config);

}  // namespace skinlaser
