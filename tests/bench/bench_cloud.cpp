// Writes the benchmarks' raw-scan-sized cloud: the built-in head sampled at 1.8 million points per m^2
// (about 300 000 points, coloured, with normals), the cloud lasso_bench selects in and frame_rate_bench.sh
// orbits.   bench_cloud OUT.ply [points-per-m2]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipeline/assets.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/mesh.hpp"

using namespace skinlaser;

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: bench_cloud OUT.ply [points-per-m2]\n");
    return 2;
  }
  auto mesh = loadMesh(builtinHeadPath());
  if (!mesh) {
    std::fprintf(stderr, "bench_cloud: %s\n", mesh.error().message.c_str());
    return 1;
  }
  MeshSamplingParams sampling;
  sampling.density = argc == 3 ? std::atof(argv[2]) : 1.8e6;
  auto cloud = sampleMesh(*mesh, sampling);
  if (!cloud) {
    std::fprintf(stderr, "bench_cloud: %s\n", cloud.error().message.c_str());
    return 1;
  }
  if (auto w = writeCloud(argv[1], *cloud); !w) {
    std::fprintf(stderr, "bench_cloud: %s\n", w.error().message.c_str());
    return 1;
  }
  std::printf("%zu points -> %s\n", cloud->size(), argv[1]);
  return 0;
}
