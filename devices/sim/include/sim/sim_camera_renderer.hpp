#pragma once
// Renders one simulated RGB-D frame: the head mesh placed at T_B_H, seen by a pinhole camera at T_B_C
// (colour and depth from one render, so they are registered with one K), then the Astra Mini S sensor
// model (depth_sensor_model.hpp). Needs a current render context (render::createHeadlessContext) on
// the calling thread for its whole life, from create() to destruction.
#include <cstdint>
#include <memory>
#include <vector>

#include "pipeline/camera_intrinsics.hpp"
#include "pipeline/cloud.hpp"
#include "pipeline/error.hpp"
#include "pipeline/image.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/transform.hpp"
#include "sim/depth_sensor_model.hpp"

namespace skinlaser::sim {

struct SimCameraParams {
  CameraIntrinsics intrinsics;  ///< 640x480, f = 570 px by default (Astra Mini S-like)
  DepthSensorParams depth;
  double colorNoiseSigma = 2.0;  ///< grey levels per channel (0 = none)
  int samples = 0;               ///< MSAA samples of the colour image (0 = none); depth is one sample per pixel
  Rgb background = {90, 94, 102};
  float ambient = 0.35f;    ///< headlight shading: ambient + (1 - ambient) |n . l|
  float nearPlane = 0.10f;  ///< m, GL clip planes (the depth range itself is params.depth)
  float farPlane = 4.0f;
};

/// One rendered frame, before it gets a sequence number and a timestamp.
struct SimRgbdImages {
  Image8 color;                  ///< RGB with noise
  Image16 depth;                 ///< mm with the sensor model applied, 0 = invalid
  std::vector<float> trueDepth;  ///< exact metres along the optical axis, +infinity = background
};

Expected<void> validate(const SimCameraParams& params);

class SimCameraRenderer {
 public:
  /// Uploads the mesh (its vertices are in the head frame H, metres).
  static Expected<SimCameraRenderer> create(const TriangleMesh& head, const SimCameraParams& params);
  SimCameraRenderer(SimCameraRenderer&&) noexcept;
  SimCameraRenderer& operator=(SimCameraRenderer&&) noexcept;
  ~SimCameraRenderer();

  const SimCameraParams& params() const;
  /// Renders the head at T_B_H seen from T_B_C; noise is seeded with `seed` (same seed, same frame).
  /// The colour image is finished on a helper thread while the calling one runs the depth model.
  Expected<SimRgbdImages> render(const Pose& T_B_C, const Pose& T_B_H, std::uint64_t seed);

 private:
  struct Impl;
  explicit SimCameraRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace skinlaser::sim
