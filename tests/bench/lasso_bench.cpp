// The console's lasso over a raw-scan-sized cloud: about 300 000 points sampled from the built-in head, seen
// by a 1280x800 view 0.45 m in front of the face, a 64-corner free-hand-like lasso around the face
// (selectInPolygon, the pure function the Clean step calls on the UI thread). Target: <= 16 ms, one frame.
//   lasso_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "pipeline/assets.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/screen_selection.hpp"

using namespace skinlaser;

namespace {

struct Scene {
  std::vector<SurfacePoint> points;
  ScreenView view;
  std::vector<Eigen::Vector2d> lasso;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    auto mesh = loadMesh(builtinHeadPath());
    if (!mesh) throw std::runtime_error(mesh.error().message);
    MeshSamplingParams sampling;
    sampling.density = 1.8e6;  // points per m^2: about 300 000 over the head
    auto cloud = sampleMesh(*mesh, sampling);
    if (!cloud) throw std::runtime_error(cloud.error().message);
    out.points = cloud->points;
    // The head's frame: y up, z out of the face; the camera 0.45 m in front (its y down the image).
    CameraIntrinsics k;
    k.width = 1280;
    k.height = 800;
    k.fx = k.fy = 1100;
    k.cx = 640;
    k.cy = 400;
    Eigen::Matrix3d R;
    R.col(0) = Eigen::Vector3d::UnitX();
    R.col(1) = -Eigen::Vector3d::UnitY();
    R.col(2) = -Eigen::Vector3d::UnitZ();
    out.view = screenViewFromCamera(k, makePose(R, {0, 0, 0.45}));
    // A wobbly loop around the face, as a finger draws it.
    for (int i = 0; i < 64; ++i) {
      const double a = 2 * std::numbers::pi * i / 64;
      const double r = 260 + 25 * std::sin(5 * a);
      out.lasso.emplace_back(640 + 0.8 * r * std::cos(a), 400 + r * std::sin(a));
    }
    return out;
  }();
  return s;
}

void Lasso(benchmark::State& state, bool visibleOnly) {
  const Scene& s = scene();
  ScreenSelectionParams params;
  params.visibleOnly = visibleOnly;
  std::size_t selected = 0;
  for (auto _ : state) {
    auto mask = selectInPolygon(s.points, s.lasso, s.view, params);
    if (!mask) {
      state.SkipWithError(mask.error().message.c_str());
      return;
    }
    selected = 0;
    for (std::uint8_t m : *mask) selected += m;
    benchmark::DoNotOptimize(mask);
  }
  state.counters["points"] = static_cast<double>(s.points.size());
  state.counters["selected"] = static_cast<double>(selected);
}
BENCHMARK_CAPTURE(Lasso, all_depths, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(Lasso, visible_only, true)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
