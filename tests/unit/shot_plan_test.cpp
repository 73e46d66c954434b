// Joint planning of the seven regions of the built-in head, placed where the simulated cell seats the
// patient, segmented from a frontal view 0.4 m away with its ground-truth landmarks: every region planned,
// no overlap anywhere (seams included), hex better than s-path, every shot pose reachable and facing into
// the skin.
#include "pipeline/shot_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "pipeline/cell_config.hpp"
#include "pipeline/cloud_io.hpp"
#include "pipeline/point_index.hpp"
#include "pipeline/surface_distance.hpp"
#include "plan_checks.hpp"
#include "seated_head.hpp"

using namespace skinlaser;

namespace {

constexpr double kDensity = test::kSeatedHeadDensity;

struct SeatedHead {
  std::vector<SurfacePoint> points;
  std::vector<FaceRegion> labels;
  Eigen::Vector3d camera;
};

const SeatedHead& seatedHead() {
  static const SeatedHead h = [] {
    SeatedHead out;
    const test::SeatedHead head = test::makeSeatedHead();
    out.points = head.points;
    out.camera = head.camera;
    auto s = segmentFace(out.points, head.landmarks, head.view);
    EXPECT_TRUE(s);
    if (s) out.labels = s->labels;
    return out;
  }();
  return h;
}

ShotPlanParams planParams(ShotPattern pattern, bool crossSeams = false) {
  ShotPlanParams p;
  p.layout.pattern = pattern;
  p.disksCrossSeams = crossSeams;
  p.pointArea = 1.0 / kDensity;
  p.tool.T_E_L = defaultCellConfig().endEffector.T_E_L;
  return p;
}

/// Every shot of the plan, in the head's frame, marked on the cloud (for a look at the plan).
void dumpPlan(const SeatedHead& h, const ShotPlan& plan, const std::string& file) {
  Cloud dump;
  dump.hasColors = true;
  dump.hasNormals = true;
  std::vector<Eigen::Vector3d> centres;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) centres.push_back(s.position);
  }
  const PointIndex index(centres);
  const Pose T_H_B = defaultCellConfig().sim.T_B_H.inverse();
  for (std::size_t k = 0; k < h.points.size(); ++k) {
    SurfacePoint p = h.points[k];
    p.c = h.labels[k] == FaceRegion::None ? Rgb{120, 120, 120} : Rgb{200, 200, 200};
    if (!index.withinRadius(p.x.cast<double>(), 0.002).empty()) p.c = Rgb{220, 60, 60};
    p.x = (T_H_B * p.x.cast<double>()).cast<float>();
    p.n = (T_H_B.linear() * p.n.cast<double>()).cast<float>();
    dump.points.push_back(p);
  }
  ASSERT_TRUE(writeCloud(std::string(LASER_TEST_OUT) + "/" + file, dump));
}

void expectSoundPlan(const SeatedHead& h, const ShotPlan& plan, const char* what) {
  ASSERT_EQ(plan.regions.size(), 7u);
  std::size_t tilted = 0;
  for (const RegionPlan& r : plan.regions) {
    ASSERT_FALSE(r.error) << what << " " << r.name << ": " << r.error->message;
    EXPECT_GT(r.shots.size(), 10u) << what << " " << r.name;
    EXPECT_EQ(r.unreachable, 0u) << what << " " << r.name;
    EXPECT_LT(r.coverage.overlapFraction, 1e-4) << what << " " << r.name;
    for (const PlannedShot& shot : r.shots) {
      EXPECT_GT(shot.normal.dot(h.camera - shot.position), 0.0) << r.name << ": shot facing away";
      EXPECT_LE(shot.beamTilt, 6.0 * std::numbers::pi / 180 + 1e-9) << r.name;
      EXPECT_LT(shot.pose.T_B_L.linear().col(2).dot(shot.normal), -std::cos(shot.beamTilt) + 1e-9)
          << r.name << ": beam not into the skin";
      tilted += shot.beamTilt > 0 ? 1 : 0;
      EXPECT_TRUE(shot.joints) << r.name << ": " << shot.unreachable;
    }
  }
  std::cout << what << ": " << tilted << " shots with the beam tilted off the normal\n";
  EXPECT_LT(plan.coverage.overlapFraction, 1e-4) << what << ": overlap across the seams";
  // No two shots of the whole plan closer than one spot (seams included).
  std::vector<Eigen::Vector3d> centres;
  std::vector<Eigen::Vector3d> normals;
  for (const RegionPlan& r : plan.regions) {
    for (const PlannedShot& s : r.shots) {
      centres.push_back(s.position);
      normals.push_back(s.normal);
    }
  }
  const PointIndex index(centres);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    for (const Neighbor& nb : index.withinRadius(centres[i], 0.0041)) {
      if (nb.index == i) continue;
      EXPECT_GE(surfaceDistance(centres[i], normals[i], centres[nb.index], normals[nb.index]), 0.004 * (1 - 1e-6))
          << what << ": shots " << i << " and " << nb.index;
    }
  }
}

void report(const ShotPlan& hex, const ShotPlan& square, const char* what) {
  for (std::size_t i = 0; i < hex.regions.size(); ++i) {
    const RegionPlan& r = hex.regions[i];
    const RegionPlan& s = square.regions[i];
    std::cout << what << " " << r.name << ": hex " << r.shots.size() << " shots Phi " << r.coverage.coveredFraction
              << " | s-path " << s.shots.size() << " Phi " << s.coverage.coveredFraction << " | ratio "
              << r.coverage.coveredFraction / s.coverage.coveredFraction << " | area " << r.coverage.area * 1e4
              << " cm2\n";
  }
  std::cout << what << " all seven: hex Phi " << hex.coverage.coveredFraction << ", s-path Phi "
            << square.coverage.coveredFraction << "\n";
}

}  // namespace

TEST(ShotPlan, SevenRegionsOfTheBuiltinHeadPlannedTogether) {
  const SeatedHead& h = seatedHead();
  auto hex = planShots(h.points, h.labels, kFaceRegions, planParams(ShotPattern::Hex));
  auto square = planShots(h.points, h.labels, kFaceRegions, planParams(ShotPattern::SPath));
  ASSERT_TRUE(hex && square);
  expectSoundPlan(h, *hex, "hex");
  expectSoundPlan(h, *square, "s-path");
  report(*hex, *square, "own regions");
  // The hexagonal layout covers at least 1.12 times what the paper's does on every region (measured 1.16
  // on the forehead to 1.41 on the upper lip), and three quarters of the seven (measured 80.1 %).
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_GT(hex->regions[i].shots.size(), square->regions[i].shots.size());
    EXPECT_GE(hex->regions[i].coverage.coveredFraction, 1.12 * square->regions[i].coverage.coveredFraction)
        << hex->regions[i].name;
  }
  EXPECT_GT(hex->coverage.coveredFraction, 1.12 * square->coverage.coveredFraction);
  EXPECT_GE(hex->coverage.coveredFraction, 0.75);
  // Every disk inside its region: no sampled point of another region or of untreated skin on it.
  EXPECT_EQ(test::shotsCoveringOtherSkin(h.points, h.labels, *hex, 0.002), 0u);
  EXPECT_EQ(test::shotsCoveringOtherSkin(h.points, h.labels, *square, 0.002), 0u);
  dumpPlan(h, *hex, "shot_plan_builtin.ply");
}

TEST(ShotPlan, DisksCrossingSeamsCoverMoreAndStillNeverOverlap) {
  const SeatedHead& h = seatedHead();
  auto own = planShots(h.points, h.labels, kFaceRegions, planParams(ShotPattern::Hex));
  auto hex = planShots(h.points, h.labels, kFaceRegions, planParams(ShotPattern::Hex, true));
  auto square = planShots(h.points, h.labels, kFaceRegions, planParams(ShotPattern::SPath, true));
  ASSERT_TRUE(own && hex && square);
  expectSoundPlan(h, *hex, "hex across seams");
  report(*hex, *square, "across seams");
  // Measured 78.7 % against 78.0 % with every disk inside its own region: the regions' outlines are drawn
  // smooth through the sampling (region_raster.hpp), so disks inside them already reach the seams.
  EXPECT_GT(hex->coverage.coveredFraction, own->coverage.coveredFraction);
  EXPECT_GT(hex->coverage.coveredFraction, 1.12 * square->coverage.coveredFraction);
  EXPECT_GT(hex->coverage.coveredFraction, 0.77);
  // Disks may reach over a seam into another treated region, never off the treated skin.
  std::vector<Eigen::Vector3d> untreated;
  for (std::size_t k = 0; k < h.points.size(); ++k) {
    if (h.labels[k] == FaceRegion::None) untreated.push_back(h.points[k].x.cast<double>());
  }
  const PointIndex index(untreated);
  std::size_t reaching = 0;
  for (const RegionPlan& r : hex->regions) {
    for (const PlannedShot& s : r.shots) {
      // An untreated point on the disk (near its tangent plane, not skin behind or under a fold).
      for (const Neighbor& nb : index.withinRadius(s.position, 0.002 - 0.0005)) {
        if (std::abs((untreated[nb.index] - s.position).dot(s.normal)) < 0.001) {
          ++reaching;
          break;
        }
      }
    }
  }
  EXPECT_EQ(reaching, 0u) << "shots whose disk covers untreated skin by more than the sampling";
}

TEST(ShotPlan, ARegionThatCannotBePlannedDoesNotStopTheOthers) {
  const SeatedHead& h = seatedHead();
  std::vector<SurfacePoint> points = h.points;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (h.labels[i] == FaceRegion::Nose) points[i].n = Eigen::Vector3f::Zero();  // normals missing on the nose
  }
  auto plan = planShots(points, h.labels, kFaceRegions, planParams(ShotPattern::Hex));
  ASSERT_TRUE(plan);
  for (const RegionPlan& r : plan->regions) {
    if (r.region == FaceRegion::Nose) {
      ASSERT_TRUE(r.error);
      EXPECT_NE(r.error->message.find("normal"), std::string::npos) << r.error->message;
    } else {
      EXPECT_FALSE(r.error) << r.name;
      EXPECT_GT(r.shots.size(), 3u) << r.name;
    }
  }
  EXPECT_FALSE(planShots(points, std::vector<FaceRegion>(3), kFaceRegions, planParams(ShotPattern::Hex)));
}
