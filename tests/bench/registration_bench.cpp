// The project's registration against Open3D 0.16's on the same simulated views, side by side.
//
// Data: the built-in head rendered by the Astra-like simulated camera (as reconstruction_gltest does: a
// diffusely lit room, dlib's face found in a first view, the face pose, planViewpoints with 5 views: the
// frontal one, longitudinal +-20 deg, latitudinal +-20 deg). Each side view's cloud is built in B with a
// robot pose 5 mm and 3 deg off (seeded) and registered to the frontal one from the identity, as
// reconstructFace does. Per pair, in <out>/<pair>/:
//   source.ply      the side view's 2 mm voxel grid (x y z red green blue): point-to-plane's source
//   target.ply      the frontal view's 2 mm grid, normals (5 mm, >= 5 neighbours) facing its camera
//   source_raw.ply  the side view's finite points with colours: colored ICP's source (it voxelises itself)
//   target_raw.ply  the frontal view's, likewise
//   pair.json       T_initial (identity), T_true (the correction that undoes the injected error), the face
//                   centre, and the parameters below. Both sides read these same files.
// Parameters: ReconstructionParams' defaults (point-to-plane 10 mm, 1e-6 / 1e-6 / 30; colored levels 8/4/2
// mm with 50/30/14 iterations, correspondences within 1.5 voxel, lambda 0.968, 1e-6 / 1e-6), plus the
// constants private to registration_colored.cpp (normals from 2 voxel, >= 3 points, facing +z of B).
//
// Timed (steady clock in C++, perf_counter in Python; median of --reps after one untimed warm-up run; file
// loading excluded; both sides use the OpenMP threads OMP_NUM_THREADS allows, except PCL's normal
// estimation, which ours asks for omp_get_num_procs() threads):
//   ours   pointToPlaneIcp(source, target)  then  coloredIcp(source_raw, target_raw) from its result.
//          point-to-plane (PCL 1.13 IterativeClosestPointWithNormals): set-up converts both clouds to PCL,
//            builds a k-d tree of the target for our evaluation and PCL builds its own; per iteration: one
//            nearest-neighbour (NN) query per source point (PCL, serial), pairs beyond 10 mm dropped, the
//            linearised point-to-plane least squares; it stops when the correspondences' mean squared
//            distance changes by < 1e-12 m^2 (PCL's default absolute threshold: align() overwrites the
//            relative one registration_point_to_plane.cpp sets with the fitness epsilon, 0) or after 30
//            iterations; one serial evaluation pass at the start and one at the end.
//          colored, per level v: voxel grid of both clouds, normals of both (PCL, radius 2 v) and a second
//            radius search dropping points with < 3 points around, k-d tree and colour gradients of the
//            target (all neighbours within 2 v, >= 4 besides the point); per iteration: one NN query per
//            source point with the Jacobians accumulated (OpenMP), a 6x6 solve, then a second full NN pass
//            (serial) for fitness and rmse; stop when |dFitness| / fitness and |dRmse| / rmse < 1e-6.
//          Every NN query goes through FLANN's knnSearch, which opens an OpenMP parallel region per call.
//   Open3D (tests/bench/open3d_registration.py, python3-open3d): registration_icp with
//            TransformationEstimationPointToPlane on the same grids; per iteration: the step from the
//            current correspondences, then one NN pass (OpenMP) giving the next correspondences, fitness and
//            rmse; stop when |dFitness| < 1e-6 and |dRmse| < 1e-6 m (absolute changes, despite the names).
//          colored, per level, the same preparation with Open3D's calls: voxel_down_sample of both,
//            estimate_normals (radius 2 v) and orient_normals_towards_camera_location (the same viewpoint)
//            on both, remove_radius_outlier (< 3 points within 2 v); registration_colored_icp then builds the
//            target's k-d tree and gradients (radius 2 x 1.5 v = 3 v, at most 30 neighbours, >= 4 with the
//            point) and iterates as its point-to-plane does.
//   Open3D=it: Open3D again with thresholds 0 and exactly our iteration counts (point-to-plane, then each
//            colored level, counted by an untimed level-by-level run of ours): the same number of steps.
// Errors (the same code for both sides): E = T_estimated T_true^-1, the face centre's displacement by E in
// mm and E's angle in deg. Fitness / rmse: as each side reports it for its last (2 mm) level, and "common":
// both final transforms evaluated by this program on the 2 mm grids (source.ply onto target.ply, 3 mm).
//
//   OMP_NUM_THREADS=1 registration_bench [--reps N] [--seed S] [--seeds N] [--out DIR] [--python PATH (default
//   /usr/bin/python3)]
// --seed S (default 1): the injected errors are drawn from seed 10 + S and the camera noise of view i from
// 100 S + i, so that several seeds give independent pairs.
// --seeds N: N seeds from S on, each printed as above, then their sum: time, mean and worst error per side,
// and on how many pairs ours was the nearer to the truth.
// Exit code 0 when our figures were produced (with or without the peer), 1 otherwise.
#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pipeline/assets.hpp"
#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/face_landmarks.hpp"
#include "pipeline/face_pose.hpp"
#include "pipeline/mesh.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/reconstruction.hpp"
#include "pipeline/rgbd_cloud.hpp"
#include "pipeline/scan_viewpoints.hpp"
#include "render/render_context.hpp"
#include "sim/sim_camera_renderer.hpp"
#include "simulated_viewpoints.hpp"

using namespace skinlaser;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// registration_colored.cpp's private constants, handed to the peer.
constexpr double kCorrespondenceFactor = 1.5;  // correspondences within 1.5 voxel
constexpr double kNormalRadiusFactor = 2.0;    // normals from the points within 2 voxel
constexpr int kNormalMinNeighbours = 3;        // fewer points there (itself included): dropped
constexpr double kViewpointOffset = 10.0;      // m, normals face centroid + 10 m along +z of B

struct Pair {
  std::string name;
  fs::path dir;
  Pose T_true = Pose::Identity();  ///< maps the view's cloud (in B by the robot's pose) where it belongs
  Eigen::Vector3d faceCentre = Eigen::Vector3d::Zero();  ///< in B
};

struct SideResult {
  double p2pMs = 0, coloredMs = 0, totalMs = 0;  ///< medians
  int p2pIterations = 0, coloredIterations = 0;
  Pose T = Pose::Identity();
  double fitness = 0, rmse = 0;              ///< as the side reports its last level
  double commonFitness = 0, commonRmse = 0;  ///< evaluated here on the 2 mm grids
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v[(v.size() - 1) / 2] + v[v.size() / 2]) / 2;
}

json toJson(const Pose& T) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

Pose poseFromJson(const json& rows) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = rows.at(r).at(c).get<double>();
  }
  Pose T;
  T.matrix() = M;
  return T;
}

/// Translation error at the face centre (m) and rotation error (rad) of an estimated correction.
std::array<double, 2> poseError(const Pose& T_est, const Pair& pair) {
  const Pose E = T_est * pair.T_true.inverse();
  return {(E * pair.faceCentre - pair.faceCentre).norm(), Eigen::AngleAxisd(E.linear()).angle()};
}

/// Fitness and rmse of T on the 2 mm grids (nearest target point within `distance`), one code for both sides.
std::array<double, 2> commonEvaluation(const Cloud& source, const Cloud& target, const Pose& T, double distance) {
  std::vector<Eigen::Vector3d> tx;
  for (const SurfacePoint& p : target.points) tx.push_back(p.x.cast<double>());
  const PointIndex index(tx);
  double sum2 = 0;
  std::size_t n = 0;
  for (const SurfacePoint& p : source.points) {
    const auto nn = index.nearest(T * p.x.cast<double>(), 1);
    if (nn.empty() || nn[0].distance2 > distance * distance) continue;
    sum2 += nn[0].distance2;
    ++n;
  }
  return {source.empty() ? 0.0 : double(n) / double(source.size()), n ? std::sqrt(sum2 / double(n)) : 0.0};
}

json paramsJson(const ReconstructionParams& p) {
  json levels = json::array();
  for (const ColoredIcpLevel& l : p.colored.levels)
    levels.push_back({{"voxel", l.voxel}, {"max_iterations", l.maxIterations}});
  return {{"point_to_plane",
           {{"max_correspondence", p.icp.maxCorrespondence},
            {"relative_fitness", p.icp.criteria.relativeFitness},
            {"relative_rmse", p.icp.criteria.relativeRmse},
            {"max_iterations", p.icp.criteria.maxIterations}}},
          {"colored",
           {{"levels", levels},
            {"correspondence_factor", kCorrespondenceFactor},
            {"lambda_geometric", p.colored.lambdaGeometric},
            {"relative_fitness", p.colored.relativeFitness},
            {"relative_rmse", p.colored.relativeRmse},
            {"normal_radius_factor", kNormalRadiusFactor},
            {"normal_min_neighbours", kNormalMinNeighbours},
            {"viewpoint_offset", kViewpointOffset}}}};
}

Expected<void> writeText(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) return makeError(ErrorCode::Io, "cannot write " + path.string());
  return {};
}

/// Renders the views, prepares them as reconstructFace does and writes one folder per side view.
Expected<std::vector<Pair>> writePairs(const fs::path& out, const ReconstructionParams& params, int seed) {
  auto context = render::createHeadlessContext();
  if (!context) return tl::unexpected(context.error());
  auto mesh = loadMesh(builtinHeadPath());
  if (!mesh) return tl::unexpected(mesh.error());
  const CellConfig config = defaultCellConfig();
  const Pose T_B_H = config.sim.T_B_H;
  sim::SimCameraParams cam;
  cam.ambient = 1.0f;  // colours that do not change with the viewpoint, as colored ICP assumes
  auto renderer = sim::SimCameraRenderer::create(*mesh, cam);
  if (!renderer) return tl::unexpected(renderer.error());
  auto landmarker = FaceLandmarker::create();
  if (!landmarker) return tl::unexpected(landmarker.error());
  const CameraIntrinsics& K = cam.intrinsics;

  // The face from a first view 0.45 m in front of the head, then the scan's viewpoints around it.
  auto scan = test::planSimulatedViewpoints(*renderer, *landmarker, K, T_B_H, config.endEffector.T_E_C, 5);
  if (!scan) return tl::unexpected(scan.error());
  const Pose T_B_F = scan->T_B_F;
  const ViewpointPlan* viewpoints = &scan->plan;

  std::mt19937 rng(static_cast<std::uint32_t>(10 + seed));
  std::normal_distribution<double> gauss;
  auto unit = [&] { return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized(); };
  std::vector<ViewCloud> views;
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < viewpoints->visit.size(); ++i) {
    const Viewpoint& v = viewpoints->visit[i];
    auto images = renderer->render(v.T_B_C, T_B_H, static_cast<std::uint64_t>(100 * seed) + i);
    if (!images) return tl::unexpected(images.error());
    auto face = landmarker->detectPrimary(images->color);
    if (!face) return tl::unexpected(face.error());
    auto crop = faceCrop(face->face.box, K.width, K.height);
    if (!crop) return tl::unexpected(crop.error());
    // The robot's idea of the camera: exact for the frontal view, 5 mm and 3 deg off for the others.
    Pose T_B_C_robot = v.T_B_C;
    if (i > 0) {
      const Eigen::Vector3d axis = unit(), direction = unit();
      T_B_C_robot = v.T_B_C * makePose(Eigen::AngleAxisd(3 * kDeg, axis).toRotationMatrix(), 0.005 * direction);
    }
    auto cloud = rgbdToCloud(images->color, images->depth, K, T_B_C_robot, *crop);
    if (!cloud) return tl::unexpected(cloud.error());
    views.push_back({std::move(*cloud), T_B_C_robot.translation()});
    if (i > 0) {
      char name[64];
      std::snprintf(name, sizeof name, "%s%+.0f", toString(v.kind), v.angle / kDeg);
      pairs.push_back({name, out / name, v.T_B_C * T_B_C_robot.inverse(), T_B_F.translation()});
    }
  }
  if (pairs.empty()) return makeError(ErrorCode::Degenerate, "no side viewpoint is reachable");

  // reconstructFace's preparation: the frontal 2 mm grid with normals facing its camera (the target), each
  // side view's 2 mm grid (the source, without normals); colored ICP takes the views' clouds themselves.
  const std::vector<Eigen::Vector3d> frontalCamera{views[0].camera};
  auto frontalGrid = voxelDownsample(views[0].cloud, params.voxel);
  if (!frontalGrid) return tl::unexpected(frontalGrid.error());
  auto target = estimateNormals(*frontalGrid, frontalCamera, params.normals);
  if (!target) return tl::unexpected(target.error());
  const Cloud targetRaw = removeNonFinite(views[0].cloud);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& pair = pairs[k];
    auto source = voxelDownsample(views[k + 1].cloud, params.voxel);
    if (!source) return tl::unexpected(source.error());
    fs::create_directories(pair.dir);
    const std::vector<std::pair<const char*, Cloud>> files{{"source.ply", *source},
                                                           {"target.ply", *target},
                                                           {"source_raw.ply", removeNonFinite(views[k + 1].cloud)},
                                                           {"target_raw.ply", targetRaw}};
    for (const auto& [file, cloud] : files) {
      if (auto ok = writeCloud((pair.dir / file).string(), cloud); !ok) return tl::unexpected(ok.error());
    }
    const json meta = {{"name", pair.name},
                       {"T_initial", toJson(Pose::Identity())},
                       {"T_true", toJson(pair.T_true)},
                       {"face_centre", {pair.faceCentre.x(), pair.faceCentre.y(), pair.faceCentre.z()}},
                       {"params", paramsJson(params)}};
    if (auto ok = writeText(pair.dir / "pair.json", meta.dump(2) + "\n"); !ok) return tl::unexpected(ok.error());
  }
  return pairs;
}

struct PairClouds {
  Cloud source, target, sourceRaw, targetRaw;
};

Expected<PairClouds> readPair(const fs::path& dir) {
  PairClouds c;
  const std::pair<const char*, Cloud*> files[] = {{"source.ply", &c.source},
                                                  {"target.ply", &c.target},
                                                  {"source_raw.ply", &c.sourceRaw},
                                                  {"target_raw.ply", &c.targetRaw}};
  for (const auto& [file, cloud] : files) {
    auto read = readPly((dir / file).string());
    if (!read) return tl::unexpected(read.error());
    *cloud = std::move(*read);
  }
  return c;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Our two stages on the pair's files, `reps` timed runs after a warm-up.
Expected<SideResult> runOurs(const PairClouds& c, const ReconstructionParams& params, int reps) {
  std::vector<double> p2pMs, coloredMs, totalMs;
  RegistrationResult geometric, colored;
  for (int rep = -1; rep < reps; ++rep) {  // rep -1: the warm-up
    const auto t0 = std::chrono::steady_clock::now();
    auto g = pointToPlaneIcp(c.source, c.target, Pose::Identity(), params.icp);
    const double t1 = msSince(t0);
    if (!g) return tl::unexpected(g.error());
    const auto t2 = std::chrono::steady_clock::now();
    auto col = coloredIcp(c.sourceRaw, c.targetRaw, g->T, params.colored);
    const double t3 = msSince(t2);
    if (!col) return tl::unexpected(col.error());
    geometric = *g;
    colored = *col;
    if (rep < 0) continue;
    p2pMs.push_back(t1);
    coloredMs.push_back(t3);
    totalMs.push_back(t1 + t3);
  }
  SideResult r;
  r.p2pMs = median(p2pMs);
  r.coloredMs = median(coloredMs);
  r.totalMs = median(totalMs);
  r.p2pIterations = geometric.iterations;
  r.coloredIterations = colored.iterations;
  r.T = colored.T;
  r.fitness = colored.fitness;
  r.rmse = colored.rmse;
  return r;
}

/// Our iteration counts, point-to-plane then each colored level (coloredIcp reports only their sum): an
/// untimed run one level at a time, each from the previous level's result, as coloredIcp itself goes on.
Expected<std::string> ourIterationCounts(const PairClouds& c, const ReconstructionParams& params) {
  auto g = pointToPlaneIcp(c.source, c.target, Pose::Identity(), params.icp);
  if (!g) return tl::unexpected(g.error());
  std::string counts = std::to_string(g->iterations);
  Pose T = g->T;
  for (const ColoredIcpLevel& level : params.colored.levels) {
    ColoredIcpParams one = params.colored;
    one.levels = {level};
    auto r = coloredIcp(c.sourceRaw, c.targetRaw, T, one);
    if (!r) return tl::unexpected(r.error());
    counts += "," + std::to_string(r->iterations);
    T = r->T;
  }
  return counts;
}

std::string shellQuoted(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

/// The Python that runs the peer: Debian's, the only one that imports python3-open3d (--python overrides).
std::string peerPython = LASER_PEER_PYTHON;

bool peerAvailable() {
  const std::string probe = shellQuoted(peerPython) + " -c 'import open3d' >/dev/null 2>&1";
  return std::system(probe.c_str()) == 0;
}

SideResult sideFromJson(const json& j) {
  SideResult r;
  const json& g = j.at("point_to_plane");
  const json& c = j.at("colored");
  r.p2pMs = g.at("ms").get<double>();
  r.coloredMs = c.at("ms").get<double>();
  r.totalMs = j.at("total_ms").get<double>();
  r.p2pIterations = g.at("iterations").get<int>();
  r.coloredIterations = c.at("iterations").get<int>();
  r.T = poseFromJson(c.at("T"));
  r.fitness = c.at("fitness").get<double>();
  r.rmse = c.at("rmse").get<double>();
  return r;
}

struct PeerResult {
  SideResult own;             ///< Open3D's stopping rule with the project's thresholds
  SideResult sameIterations;  ///< exactly the project's iteration counts
  std::string version;
};

/// Open3D's two stages on the same files (the script prints one JSON object); an error message otherwise.
Expected<PeerResult> runOpen3d(const Pair& pair, int reps, const std::string& sameIterations) {
  const std::string command = shellQuoted(peerPython) + " " + shellQuoted(LASER_OPEN3D_SCRIPT) + " --pair " +
                              shellQuoted(pair.dir.string()) + " --reps " + std::to_string(reps) +
                              " --same-iterations " + sameIterations + " 2>" +
                              shellQuoted((pair.dir / "open3d_stderr.txt").string());
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return makeError(ErrorCode::Io, "cannot start " + command);
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, n);
  if (pclose(pipe) != 0) {
    return makeError(ErrorCode::Io, "the Open3D script failed; see " + (pair.dir / "open3d_stderr.txt").string());
  }
  try {
    const json j = json::parse(text);
    return PeerResult{sideFromJson(j), sideFromJson(j.at("same_iterations")), j.at("open3d").get<std::string>()};
  } catch (const json::exception& e) {
    return makeError(ErrorCode::FileCorrupt,
                     std::string("the Open3D script's output is not the expected JSON: ") + e.what());
  }
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct PairResult {
  SideResult ours;
  std::optional<PeerResult> peer;
};

void printRow(const char* label, const char* side, const SideResult& r, const Pair& p) {
  const auto [t, a] = poseError(r.T, p);
  std::printf("%-20s %-9s %8.1f %4d %9.1f %4d %9.1f %8.4f %8.4f %7.4f %7.4f %7.4f %7.4f\n", label, side, r.p2pMs,
              r.p2pIterations, r.coloredMs, r.coloredIterations, r.totalMs, t * 1e3, a / kDeg, r.fitness, r.rmse * 1e3,
              r.commonFitness, r.commonRmse * 1e3);
}

void printRatio(const char* side, const SideResult& ours, const SideResult& peer) {
  std::printf("%-20s %-9s %8.2f %4s %9.2f %4s %9.2f\n", "", side, ours.p2pMs / peer.p2pMs, "",
              ours.coloredMs / peer.coloredMs, "", ours.totalMs / peer.totalMs);
}

/// Sums of the times and iterations over the pairs; the worst errors.
struct Totals {
  SideResult sum;
  double worstMm = 0, worstDeg = 0, sumMm = 0, sumDeg = 0;
  int pairs = 0;
  void add(const SideResult& r, const Pair& p) {
    sum.p2pMs += r.p2pMs;
    sum.coloredMs += r.coloredMs;
    sum.totalMs += r.totalMs;
    sum.p2pIterations += r.p2pIterations;
    sum.coloredIterations += r.coloredIterations;
    const auto [t, a] = poseError(r.T, p);
    worstMm = std::max(worstMm, t * 1e3);
    worstDeg = std::max(worstDeg, a / kDeg);
    sumMm += t * 1e3;
    sumDeg += a / kDeg;
    ++pairs;
  }
  void print(const char* label, const char* side) const {
    std::printf("%-20s %-9s %8.1f %4d %9.1f %4d %9.1f %8.4f %8.4f\n", label, side, sum.p2pMs, sum.p2pIterations,
                sum.coloredMs, sum.coloredIterations, sum.totalMs, worstMm, worstDeg);
  }
  void printMean(const char* label, const char* side) const {
    std::printf("%-20s %-9s %8s %4s %9s %4s %9s %8.4f %8.4f\n", label, side, "", "", "", "", "", sumMm / pairs,
                sumDeg / pairs);
  }
};

}  // namespace

/// Totals of each side over several seeds' pairs, and the pairs where ours was the more accurate.
struct SeedTotals {
  Totals ours, own;
  int pairs = 0, oursNearerMm = 0, oursNearerDeg = 0;
  bool peer = true;
};

/// One seed's pairs: written, registered by both sides, printed. Adds to `all`; 0 when our figures were
/// produced.
int runSeed(int seed, int reps, const fs::path& out, SeedTotals& all) {
  const ReconstructionParams params;  // the reconstruction's defaults, for both sides
  auto pairs = writePairs(out, params, seed);
  if (!pairs) {
    std::fprintf(stderr, "registration_bench: preparing the views failed: %s\n", pairs.error().message.c_str());
    return 1;
  }
  const bool peer = peerAvailable();
  if (!peer) {
    std::printf("peer not run: %s cannot import open3d (install the Debian package python3-open3d); our figures only\n",
                peerPython.c_str());
  }
  std::printf("registration_bench: %zu pairs in %s, seed %d, median of %d runs, %d OpenMP threads, load average %s\n",
              pairs->size(), out.c_str(), seed, reps, omp_get_max_threads(), loadAverage().c_str());

  const double commonDistance = kCorrespondenceFactor * params.colored.levels.back().voxel;
  std::vector<PairResult> results;
  std::string version = "(not run)";
  for (const Pair& pair : *pairs) {
    auto clouds = readPair(pair.dir);
    if (!clouds) {
      std::fprintf(stderr, "registration_bench: %s\n", clouds.error().message.c_str());
      return 1;
    }
    auto ours = runOurs(*clouds, params, reps);
    auto counts = ourIterationCounts(*clouds, params);
    if (!ours || !counts) {
      std::fprintf(stderr, "registration_bench: ours failed on %s: %s\n", pair.name.c_str(),
                   (!ours ? ours.error() : counts.error()).message.c_str());
      return 1;
    }
    PairResult result{*ours, std::nullopt};
    if (peer) {
      auto r = runOpen3d(pair, reps, *counts);
      if (r) {
        result.peer = *r;
        version = r->version;
      } else {
        std::printf("peer not run on %s: %s\n", pair.name.c_str(), r.error().message.c_str());
      }
    }
    std::vector<SideResult*> sides{&result.ours};
    if (result.peer) sides.insert(sides.end(), {&result.peer->own, &result.peer->sameIterations});
    for (SideResult* r : sides) {
      const auto [f, e] = commonEvaluation(clouds->source, clouds->target, r->T, commonDistance);
      r->commonFitness = f;
      r->commonRmse = e;
    }
    results.push_back(result);
  }

  std::printf(
      "\nOpen3D %s via %s. Times in ms (median), it = iterations (colored: all levels). Open3D: its own\n"
      "stopping rule with our thresholds; Open3D=it: exactly our iteration counts. err: the estimate against\n"
      "the true correction (the injected error in brackets), at the face centre and in angle. fit / rmse: as\n"
      "each side reports its 2 mm level; c.fit / c.rmse: evaluated here on the 2 mm grids within %.0f mm.\n\n",
      version.c_str(), peerPython.c_str(), commonDistance * 1e3);
  std::printf("%-20s %-9s %8s %4s %9s %4s %9s %8s %8s %7s %7s %7s %7s\n", "pair", "side", "p2p ms", "it", "color ms",
              "it", "total ms", "err mm", "err deg", "fit", "rmse mm", "c.fit", "c.rmse");
  Totals ours, own, same;
  bool allPeer = peer;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const Pair& p = (*pairs)[k];
    const PairResult& r = results[k];
    const auto [t0, a0] = poseError(Pose::Identity(), p);
    char injected[64];
    std::snprintf(injected, sizeof injected, "(%.2f mm %.2f deg)", t0 * 1e3, a0 / kDeg);
    printRow(p.name.c_str(), "ours", r.ours, p);
    ours.add(r.ours, p);
    if (!r.peer) {
      std::printf("%-20s %-9s peer not run\n", injected, "Open3D");
      allPeer = false;
      continue;
    }
    printRow(injected, "Open3D", r.peer->own, p);
    printRow("", "Open3D=it", r.peer->sameIterations, p);
    printRatio("ratio", r.ours, r.peer->own);
    printRatio("ratio=it", r.ours, r.peer->sameIterations);
    own.add(r.peer->own, p);
    same.add(r.peer->sameIterations, p);
  }
  std::printf("\n");
  std::printf("overall: times and iterations summed over the pairs, errors of the worst pair\n");
  ours.print("overall", "ours");
  if (allPeer) {
    own.print("", "Open3D");
    same.print("", "Open3D=it");
    printRatio("ratio", ours.sum, own.sum);
    printRatio("ratio=it", ours.sum, same.sum);
    std::printf("mean error over the pairs\n");
    ours.printMean("mean", "ours");
    own.printMean("", "Open3D");
    same.printMean("", "Open3D=it");
  } else {
    std::printf("%-20s %-9s peer not run (overall)\n", "", "Open3D");
  }
  for (std::size_t k = 0; k < results.size(); ++k) {
    const Pair& p = (*pairs)[k];
    const PairResult& r = results[k];
    all.ours.add(r.ours, p);
    ++all.pairs;
    if (!r.peer) {
      all.peer = false;
      continue;
    }
    all.own.add(r.peer->own, p);
    const auto [to, ao] = poseError(r.ours.T, p);
    const auto [tp, ap] = poseError(r.peer->own.T, p);
    all.oursNearerMm += to <= tp;
    all.oursNearerDeg += ao <= ap;
  }
  std::printf("\nload average at the end %s\n", loadAverage().c_str());
  return 0;
}

int main(int argc, char** argv) {
  int reps = 7, seed = 1, seeds = 1;
  fs::path out = LASER_BENCH_OUT;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--seeds" && i + 1 < argc) {
      seeds = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (arg == "--python" && i + 1 < argc) {
      peerPython = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--reps N] [--seed S] [--seeds N] [--out DIR] [--python PATH]\n", argv[0]);
      return 1;
    }
  }
  SeedTotals all;
  for (int k = 0; k < seeds; ++k) {
    if (k > 0) std::printf("\n");
    const int code = runSeed(seed + k, reps, seeds > 1 ? out / ("seed" + std::to_string(seed + k)) : out, all);
    if (code != 0) return code;
  }
  if (seeds > 1) {
    std::printf("\nall %d seeds (%d pairs): times summed, errors mean and worst\n", seeds, all.pairs);
    std::printf("%-9s %9s %8s %8s %8s %8s\n", "side", "total ms", "mean mm", "mean deg", "worst mm", "worst deg");
    auto row = [](const char* side, const Totals& t) {
      std::printf("%-9s %9.1f %8.4f %8.4f %8.4f %8.4f\n", side, t.sum.totalMs, t.sumMm / t.pairs, t.sumDeg / t.pairs,
                  t.worstMm, t.worstDeg);
    };
    row("ours", all.ours);
    if (all.peer) {
      row("Open3D", all.own);
      std::printf("ratio %.2f; ours the nearer to the truth on %d of %d pairs in translation, %d in angle\n",
                  all.ours.sum.totalMs / all.own.sum.totalMs, all.oursNearerMm, all.pairs, all.oursNearerDeg);
    }
  }
  return 0;
}
