#include "sim/sim_camera_renderer.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "render/camera.hpp"
#include "render/drawables.hpp"
#include "render/offscreen_target.hpp"

namespace skinlaser::sim {

struct SimCameraRenderer::Impl {
  SimCameraParams params;
  render::OffscreenTarget target;
  render::MeshDrawable mesh;
  // Readback buffers, kept from frame to frame.
  std::vector<std::uint8_t> rgba;
  std::vector<float> depthBuffer;
};

Expected<void> validate(const SimCameraParams& p) {
  const auto bad = [](const std::string& what) -> Expected<void> {
    return makeError(ErrorCode::InvalidArgument, "sim camera: " + what);
  };
  if (!p.intrinsics.valid()) return bad("intrinsics are invalid");
  if (!(p.depth.minDepth > 0) || !(p.depth.maxDepth > p.depth.minDepth))
    return bad("depth range must satisfy 0 < min < max");
  if (!(p.depth.noiseK >= 0) || !std::isfinite(p.depth.noiseK)) return bad("noise coefficient must be >= 0");
  if (!(p.depth.maxIncidenceAngle > 0) || !(p.depth.maxIncidenceAngle <= M_PI / 2))
    return bad("maximum incidence angle must be in (0, 90] degrees");
  if (!(p.depth.edgeJump > 0) || p.depth.edgeRadius < 0) return bad("edge jump must be > 0 and radius >= 0");
  if (!(p.colorNoiseSigma >= 0)) return bad("colour noise must be >= 0");
  if (!(p.nearPlane > 0) || !(p.farPlane > p.nearPlane) || !(p.nearPlane < p.depth.minDepth) ||
      !(p.farPlane > p.depth.maxDepth))
    return bad("clip planes must enclose the depth range");
  return {};
}

Expected<SimCameraRenderer> SimCameraRenderer::create(const TriangleMesh& head, const SimCameraParams& params) {
  if (auto ok = validate(params); !ok) return tl::unexpected(ok.error());
  if (head.triangles.empty()) return makeError(ErrorCode::InvalidArgument, "sim camera: the head mesh is empty");
  auto target = render::OffscreenTarget::create(params.intrinsics.width, params.intrinsics.height, params.samples);
  if (!target) return tl::unexpected(target.error());
  auto mesh = render::MeshDrawable::create(head);
  if (!mesh) return tl::unexpected(mesh.error());
  return SimCameraRenderer(std::make_unique<Impl>(Impl{params, std::move(*target), std::move(*mesh)}));
}

SimCameraRenderer::SimCameraRenderer(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
SimCameraRenderer::SimCameraRenderer(SimCameraRenderer&&) noexcept = default;
SimCameraRenderer& SimCameraRenderer::operator=(SimCameraRenderer&&) noexcept = default;
SimCameraRenderer::~SimCameraRenderer() = default;

const SimCameraParams& SimCameraRenderer::params() const {
  return m_impl->params;
}

Expected<SimRgbdImages> SimCameraRenderer::render(const Pose& T_B_C, const Pose& T_B_H, std::uint64_t seed) {
  if (!T_B_C.matrix().allFinite() || !T_B_H.matrix().allFinite())
    return makeError(ErrorCode::InvalidArgument, "sim camera: camera or head pose is not finite");
  const SimCameraParams& p = m_impl->params;
  const CameraIntrinsics& K = p.intrinsics;
  const Eigen::Vector4f background(p.background[0] / 255.0f, p.background[1] / 255.0f, p.background[2] / 255.0f, 1);
  m_impl->target.clear(background);
  m_impl->mesh.setModelMatrix(T_B_H.matrix().cast<float>());
  const render::ViewParams view{render::viewFromPose(T_B_C),
                                render::projectionFromIntrinsics(K, p.nearPlane, p.farPlane), K.width, K.height};
  render::MeshStyle style;
  style.ambient = p.ambient;
  if (auto ok = m_impl->mesh.draw(view, style); !ok) return tl::unexpected(ok.error());
  if (auto ok = m_impl->target.readColorBottomUp(m_impl->rgba); !ok) return tl::unexpected(ok.error());
  if (auto ok = m_impl->target.readDepthBufferBottomUp(m_impl->depthBuffer); !ok) return tl::unexpected(ok.error());

  // Colour on a helper thread while this one does depth (each is deterministic on its own); GL rows
  // count from the bottom.
  const std::size_t W = std::size_t(K.width), H = std::size_t(K.height);
  SimRgbdImages out;
  const auto colour = [&] {
    out.color = Image8(K.width, K.height, 3);
    for (std::size_t y = 0; y < H; ++y) {
      const std::uint8_t* src = m_impl->rgba.data() + (H - 1 - y) * W * 4;
      std::uint8_t* dst = out.color.data.data() + y * W * 3;
      for (std::size_t x = 0; x < W; ++x)
        for (std::size_t c = 0; c < 3; ++c) dst[x * 3 + c] = src[x * 4 + c];
    }
    addColorNoise(out.color, p.colorNoiseSigma, seed);
  };
  std::jthread helper;
  try {
    helper = std::jthread(colour);
  } catch (const std::system_error&) {
    colour();
  }
  out.trueDepth.resize(W * H);
  for (std::size_t y = 0; y < H; ++y) {
    const float* d = m_impl->depthBuffer.data() + (H - 1 - y) * W;
    float* z = out.trueDepth.data() + y * W;
    for (std::size_t x = 0; x < W; ++x) z[x] = render::linearDepth(d[x], p.nearPlane, p.farPlane);
  }
  out.depth = applyDepthSensorModel(out.trueDepth, K, p.depth, seed);
  if (helper.joinable()) helper.join();
  return out;
}

}  // namespace skinlaser::sim
