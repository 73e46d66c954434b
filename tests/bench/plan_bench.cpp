// Segmentation and shot planning on the built-in head seated in the cell (ground-truth landmarks of the
// frontal view 0.4 m away):
//  - SegmentFace/100k: about 100 000 points labelled with the seven regions (target: <= 10 ms);
//  - PlanSevenRegions/hex, /s-path: all seven regions planned together from the 200 000-point cloud,
//    tool poses and UR5 reachability included (target: <= 50 ms);
//  - ShotZones: the TOF zone of every shot of the hexagonal plan (three rays per shot cast on the cloud),
//    and /every_point: the same with every point tested for every ray (castTofRays per shot), for the ratio;
//  - LayoutOneRegion/forehead: the shot layout of the largest region alone.
//   plan_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <map>
#include <stdexcept>

#include "pipeline/shot_plan.hpp"
#include "pipeline/shot_zones.hpp"
#include "seated_head.hpp"

using namespace skinlaser;

namespace {

struct Labelled {
  test::SeatedHead head;
  std::vector<FaceRegion> labels;
};

const Labelled& labelled(double density) {
  static std::map<double, Labelled> cache;
  auto it = cache.find(density);
  if (it == cache.end()) {
    Labelled l;
    l.head = test::makeSeatedHead(density);
    auto s = segmentFace(l.head.points, l.head.landmarks, l.head.view);
    if (!s) throw std::runtime_error(s.error().message);
    l.labels = s->labels;
    it = cache.emplace(density, std::move(l)).first;
  }
  return it->second;
}

void SegmentFace(benchmark::State& state) {
  const Labelled& l = labelled(6.0e5);
  for (auto _ : state) {
    auto s = segmentFace(l.head.points, l.head.landmarks, l.head.view);
    benchmark::DoNotOptimize(s);
  }
  state.counters["points"] = static_cast<double>(l.head.points.size());
}
BENCHMARK(SegmentFace)->Name("SegmentFace/100k")->Unit(benchmark::kMillisecond)->UseRealTime();

void PlanSevenRegions(benchmark::State& state, ShotPattern pattern) {
  const Labelled& l = labelled(test::kSeatedHeadDensity);
  ShotPlanParams params;
  params.layout.pattern = pattern;
  params.tool.T_E_L = defaultCellConfig().endEffector.T_E_L;
  std::size_t shots = 0;
  double phi = 0;
  for (auto _ : state) {
    auto plan = planShots(l.head.points, l.labels, kFaceRegions, params);
    if (!plan) {
      state.SkipWithError(plan.error().message.c_str());
      return;
    }
    shots = 0;
    for (const RegionPlan& r : plan->regions) shots += r.shots.size();
    phi = plan->coverage.coveredFraction;
  }
  state.counters["points"] = static_cast<double>(l.head.points.size());
  state.counters["shots"] = static_cast<double>(shots);
  state.counters["phi"] = phi;
}
BENCHMARK_CAPTURE(PlanSevenRegions, hex, ShotPattern::Hex)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(PlanSevenRegions, s_path, ShotPattern::SPath)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The hexagonal plan of the seven regions on the 200 000-point head (made once).
const ShotPlan& hexPlan() {
  static const ShotPlan plan = [] {
    const Labelled& l = labelled(test::kSeatedHeadDensity);
    ShotPlanParams params;
    params.tool.T_E_L = defaultCellConfig().endEffector.T_E_L;
    auto p = planShots(l.head.points, l.labels, kFaceRegions, params);
    if (!p) throw std::runtime_error(p.error().message);
    return *std::move(p);
  }();
  return plan;
}

/// The TOF zone of every planned shot (the three sensors' rays cast on the cloud at each shot's pose), as
/// the worker's plan task adds it to a plan.
void ShotZones(benchmark::State& state) {
  const Labelled& l = labelled(test::kSeatedHeadDensity);
  const CellConfig config = defaultCellConfig();
  ShotPlan plan = hexPlan();
  for (auto _ : state) {
    annotateShotZones(plan, l.head.points, config.endEffector.tof, config.safety);
    benchmark::DoNotOptimize(plan.regions.front().outsideOperationZone);
  }
  state.counters["points"] = static_cast<double>(l.head.points.size());
  state.counters["shots"] = static_cast<double>(shotCount(plan, true));
  state.counters["outside"] = static_cast<double>(shotsOutsideOperationZone(plan));
}
BENCHMARK(ShotZones)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The zones with the tool turned about the beam where the paper's roll leaves a shot outside the operation
/// zone (what the worker's plan task does), from the paper's poses each time.
void ShotZonesWithRoll(benchmark::State& state) {
  const Labelled& l = labelled(test::kSeatedHeadDensity);
  const CellConfig config = defaultCellConfig();
  const ShotPlan paper = hexPlan();
  ShotPlan plan;
  std::size_t rolled = 0;
  for (auto _ : state) {
    state.PauseTiming();
    plan = paper;
    state.ResumeTiming();
    rollShotsIntoOperationZone(plan, l.head.points, config.endEffector.tof, config.safety);
    rolled = 0;
    for (const RegionPlan& r : plan.regions) rolled += r.rolled;
    benchmark::DoNotOptimize(rolled);
  }
  ShotPlan before = paper;
  annotateShotZones(before, l.head.points, config.endEffector.tof, config.safety);
  state.counters["shots"] = static_cast<double>(shotCount(plan, true));
  state.counters["outside_paper_roll"] = static_cast<double>(shotsOutsideOperationZone(before));
  state.counters["outside"] = static_cast<double>(shotsOutsideOperationZone(plan));
  state.counters["rolled"] = static_cast<double>(rolled);
}
BENCHMARK(ShotZonesWithRoll)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The same readings with every point tested for every ray (castTofRays per shot), for the ratio.
void ShotZonesEveryPoint(benchmark::State& state) {
  const Labelled& l = labelled(test::kSeatedHeadDensity);
  const CellConfig config = defaultCellConfig();
  std::vector<const PlannedShot*> shots;
  for (const RegionPlan& r : hexPlan().regions) {
    for (const PlannedShot& s : r.shots) {
      if (s.joints) shots.push_back(&s);
    }
  }
  std::size_t outside = 0;
  for (auto _ : state) {
    outside = 0;
    const auto n = static_cast<std::ptrdiff_t>(shots.size());
#pragma omp parallel for schedule(dynamic, 8) reduction(+ : outside)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const auto rays = castTofRays(shots[std::size_t(i)]->pose.T_B_E, config.endEffector.tof, l.head.points);
      const std::array<double, 3> readings = {rays[0].reading, rays[1].reading, rays[2].reading};
      outside += classifyZone(readings, config.safety) != SafetyZone::Operation;
    }
  }
  state.counters["points"] = static_cast<double>(l.head.points.size());
  state.counters["shots"] = static_cast<double>(shots.size());
  state.counters["outside"] = static_cast<double>(outside);
}
BENCHMARK(ShotZonesEveryPoint)->Name("ShotZones/every_point")->Unit(benchmark::kMillisecond)->UseRealTime();

void LayoutForehead(benchmark::State& state) {
  const Labelled& l = labelled(test::kSeatedHeadDensity);
  std::vector<SurfacePoint> in, out;
  for (std::size_t i = 0; i < l.labels.size(); ++i) {
    (l.labels[i] == FaceRegion::Forehead ? in : out).push_back(l.head.points[i]);
  }
  for (auto _ : state) {
    auto layout = layoutShots(in, out, {});
    benchmark::DoNotOptimize(layout);
  }
  state.counters["points"] = static_cast<double>(in.size());
}
BENCHMARK(LayoutForehead)->Name("LayoutOneRegion/forehead")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
