// Shot layouts: the paper's flat 47 x 47 mm patch with a 4 mm spot (s-path 121 shots / 68.8 %, hex 143 /
// 81.3 %, no overlap), S order, a curved patch, a sphere (close-packed), a concave region, a narrow band (the rim
// chain, shots giving way around holes) and bad inputs.
#include "pipeline/shot_layout.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "pipeline/coverage.hpp"
#include "surface_patch.hpp"

using namespace skinlaser;

namespace {

using test::flatPatch;
using test::Patch;

SurfacePoint point(const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
  return test::surfacePoint(x, n);
}

std::vector<ShotDisk> disks(const RegionShotLayout& layout) {
  std::vector<ShotDisk> out;
  for (const LayoutShot& s : layout.shots) out.push_back({s.position, s.normal});
  return out;
}

}  // namespace

TEST(ShotLayout, PapersPatchSPathGives121ShotsAnd69Percent) {
  const Patch patch = flatPatch(0.047, 0.00025);
  ShotLayoutParams params;
  params.pattern = ShotPattern::SPath;
  auto layout = layoutShots(patch.points, {}, params);
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_EQ(layout->shots.size(), 121u);
  EXPECT_EQ(layout->rejectedSpacing, 0u);
  const Patch fine = flatPatch(0.047, 0.0001);  // scored on a finer sampling than the one planned on
  auto c = evaluateCoverage(fine.points, disks(*layout), {0.004}, fine.areas);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->coveredFraction, 0.688, 0.005);
  EXPECT_EQ(c->overlapFraction, 0.0);
  for (const LayoutShot& s : layout->shots) {  // every disk inside the patch
    EXPECT_GE(s.position.x(), 0.002 - 1e-6);
    EXPECT_LE(s.position.x(), 0.045 + 1e-6);
    EXPECT_GE(s.position.y(), 0.002 - 1e-6);
    EXPECT_LE(s.position.y(), 0.045 + 1e-6);
  }
}

TEST(ShotLayout, PapersPatchHexGives143ShotsAnd81PercentInSOrder) {
  const Patch patch = flatPatch(0.047, 0.00025);
  auto layout = layoutShots(patch.points, {}, {});
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_GE(layout->shots.size(), 143u);
  const Patch fine = flatPatch(0.047, 0.0001);
  auto c = evaluateCoverage(fine.points, disks(*layout), {0.004}, fine.areas);
  ASSERT_TRUE(c);
  EXPECT_GE(c->coveredFraction, 0.81);
  EXPECT_LT(c->overlapFraction, 1e-4);  // touching disks only
  // S order: one row after the other, alternating direction along the rows.
  int previousRow = -1;
  double previousDirection = 0;
  for (std::size_t i = 1; i < layout->shots.size(); ++i) {
    const LayoutShot& a = layout->shots[i - 1];
    const LayoutShot& b = layout->shots[i];
    if (a.row != b.row) {
      EXPECT_GT(b.row, a.row);
      continue;
    }
    const double direction = (b.position - a.position).dot(layout->rowDirection);
    if (a.row != previousRow) {
      if (previousRow >= 0) {
        EXPECT_LT(direction * previousDirection, 0) << "row " << a.row;
      }
      previousRow = a.row;
      previousDirection = direction;
    }
    EXPECT_NEAR(std::abs(direction), 0.004 * 1.002, 1e-5);
  }
}

TEST(ShotLayout, CurvedPatchKeepsSurfaceSpacingWithoutOverlap) {
  // A cheek-like cylinder patch, radius 30 mm, 60 degrees of arc by 40 mm.
  const double R = 0.05;
  std::vector<SurfacePoint> region;
  for (double a = -std::numbers::pi / 6; a <= std::numbers::pi / 6; a += 0.00025 / R) {
    for (double y = 0; y <= 0.04; y += 0.00025) {
      const Eigen::Vector3d n(std::sin(a), 0.0, std::cos(a));
      region.push_back(point(R * n + Eigen::Vector3d(0, y, 0), n));
    }
  }
  auto layout = layoutShots(region, {}, {});
  ASSERT_TRUE(layout) << layout.error().message;
  auto c = evaluateCoverage(region, disks(*layout), {0.004});
  ASSERT_TRUE(c);
  EXPECT_LT(c->overlapFraction, 2e-4);
  // 31.4 x 40 mm with every disk inside holds 8 hexagonal rows of 10 and 9 disks: 76 shots, 76 %.
  EXPECT_GE(layout->shots.size(), 73u);
  EXPECT_GT(c->coveredFraction, 0.72);
  for (const LayoutShot& s : layout->shots)
    EXPECT_NEAR(s.position.norm() > 0 ? std::hypot(s.position.x(), s.position.z()) : 0, R, 2e-4);
}

TEST(ShotLayout, ConcaveRegionKeepsDisksOutOfTheNotch) {
  // A 30 x 30 mm square with a 10 mm wide notch cut from one side; the notch's points belong to another region.
  std::vector<SurfacePoint> region, notch;
  for (double x = 0.000125; x < 0.03; x += 0.00025) {
    for (double y = 0.000125; y < 0.03; y += 0.00025) {
      const bool inNotch = x > 0.01 && x < 0.02 && y > 0.01;
      (inNotch ? notch : region).push_back(point({x, y, 0}, Eigen::Vector3d::UnitZ()));
    }
  }
  auto layout = layoutShots(region, notch, {});
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_GT(layout->shots.size(), 20u);
  for (const LayoutShot& s : layout->shots) {
    const bool clearOfNotch = s.position.x() <= 0.01 - 0.002 + 6e-4 || s.position.x() >= 0.02 + 0.002 - 6e-4 ||
                              s.position.y() <= 0.01 - 0.002 + 6e-4;
    EXPECT_TRUE(clearOfNotch) << s.position.transpose();
  }
}

TEST(ShotLayout, BadRegionsGetAReason) {
  EXPECT_FALSE(layoutShots({}, {}, {}));
  const Patch tiny = flatPatch(0.003, 0.00025);
  auto small = layoutShots(tiny.points, {}, {});
  ASSERT_FALSE(small);
  EXPECT_NE(small.error().message.find("smaller than one spot"), std::string::npos) << small.error().message;
  Patch bad = flatPatch(0.02, 0.0005);
  bad.points[7].n = Eigen::Vector3f(std::nanf(""), 0, 0);
  auto nan = layoutShots(bad.points, {}, {});
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("normal"), std::string::npos);
  ShotLayoutParams zero;
  zero.spotDiameter = 0;
  EXPECT_FALSE(layoutShots(flatPatch(0.02, 0.0005).points, {}, zero));
}

namespace {

/// A geodesic disk of radius 30 mm on a sphere of radius R (flat when R is 0), 4000 points sampled at random.
std::vector<SurfacePoint> randomCap(double R) {
  std::uint64_t state = 12345;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  std::vector<SurfacePoint> cap;
  for (int i = 0; i < 4000; ++i) {
    const double rho = 0.03 * std::sqrt(uniform()), phi = 2 * std::numbers::pi * uniform();
    if (R == 0) {
      cap.push_back(point({rho * std::cos(phi), rho * std::sin(phi), 0}, Eigen::Vector3d::UnitZ()));
      continue;
    }
    const double th = rho / R;  // close to uniform by area for a cap this small
    const Eigen::Vector3d n(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th));
    cap.push_back(point(R * n, n));
  }
  return cap;
}

}  // namespace

TEST(ShotLayout, RandomlySampledCapsHexBeatsSPathWithoutOverlap) {
  // Flat: 174 hexagonal disks (77 %) fit the 30 mm disk (centres within 28 mm: about 177 on the ideal
  // lattice), the square lattice 151 (66 %); on a sphere of radius 70 mm (a cheek) the hexagonal lattice
  // loses a few to the curvature (171, 77 %; square 149, 66 %).
  for (const double R : {0.0, 0.07}) {
    const std::vector<SurfacePoint> cap = randomCap(R);
    ShotLayoutParams sp;
    sp.pattern = ShotPattern::SPath;
    auto square = layoutShots(cap, {}, sp);
    auto hex = layoutShots(cap, {}, {});
    ASSERT_TRUE(square && hex);
    auto cs = evaluateCoverage(cap, disks(*square), {0.004});
    auto ch = evaluateCoverage(cap, disks(*hex), {0.004});
    ASSERT_TRUE(cs && ch);
    EXPECT_NEAR(ch->area, R == 0 ? std::numbers::pi * 9e-4 : 2 * std::numbers::pi * R * R * (1 - std::cos(0.03 / R)),
                0.02 * ch->area)
        << "area estimate";
    std::cout << "cap R " << R << ": s-path " << square->shots.size() << " Phi " << cs->coveredFraction << ", hex "
              << hex->shots.size() << " Phi " << ch->coveredFraction << "\n";
    EXPECT_GT(ch->coveredFraction, R == 0 ? 0.75 : 0.74) << R;
    EXPECT_GT(ch->coveredFraction, 1.1 * cs->coveredFraction) << R;
    EXPECT_LT(ch->overlapFraction, 1e-4) << R;
    EXPECT_LT(cs->overlapFraction, 1e-4) << R;
    for (const LayoutShot& s : hex->shots) {  // every disk inside the cap (geodesic distance from the pole)
      const double rho = R == 0 ? std::hypot(s.position.x(), s.position.y())
                                : R * std::acos(std::clamp(s.position.normalized().z(), -1.0, 1.0));
      EXPECT_LE(rho, 0.028 + 3e-4) << s.position.transpose();
    }
  }
}

TEST(ShotLayout, OnASphereTheHexagonalLatticeStaysCloselyPacked) {
  // The lattice grown as a front takes up the sphere's curvature site by site: two spots and more from the
  // cap's edge most shots have six neighbours about a spot away, as on a plane (measured 68 of 87; with
  // rows grown one from the other, which carry the mismatch on to their ends, 43 of 84).
  const double R = 0.05;
  const std::vector<SurfacePoint> cap = randomCap(R);
  auto hex = layoutShots(cap, {}, {});
  ASSERT_TRUE(hex);
  std::size_t inner = 0, sixfold = 0;
  for (const LayoutShot& s : hex->shots) {
    if (R * std::acos(std::clamp(s.position.normalized().z(), -1.0, 1.0)) > 0.028 - 0.008) continue;
    ++inner;
    std::size_t near = 0;
    for (const LayoutShot& o : hex->shots) near += &o != &s && (o.position - s.position).norm() < 1.1 * 0.004;
    sixfold += near == 6;
  }
  std::cout << "sphere R " << R << ": " << hex->shots.size() << " shots, " << sixfold << " of " << inner
            << " inner ones with six neighbours\n";
  EXPECT_GT(inner, 60u);
  EXPECT_GE(static_cast<double>(sixfold), 0.7 * static_cast<double>(inner));
}

TEST(ShotLayout, ARandomlySampledSquareAmidOtherSkinHoldsTheRegularLattice) {
  // The paper's 47 mm patch sampled at random (1.2 points per mm^2, as a mesh sampled for planning), amid
  // other skin sampled alike out to 10 mm round it. The nearest sample alone would draw a ragged edge half
  // a spacing either side of the true one; the vote draws it smooth, and the lattice fits as on the
  // regular grid with nothing round it (143 shots), no disk over a point of the other skin.
  std::vector<SurfacePoint> region, others;
  std::uint64_t state = 2024;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double side = 0.047, frame = 0.01;
  const auto count = static_cast<std::size_t>(1.2e6 * (side + 2 * frame) * (side + 2 * frame));
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d x(-frame + (side + 2 * frame) * uniform(), -frame + (side + 2 * frame) * uniform(), 0.0);
    const bool inside = x.x() >= 0 && x.x() <= side && x.y() >= 0 && x.y() <= side;
    (inside ? region : others).push_back(point(x, Eigen::Vector3d::UnitZ()));
  }
  auto layout = layoutShots(region, others, {});
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_GE(layout->shots.size(), 143u);
  for (const LayoutShot& s : layout->shots) {
    for (const SurfacePoint& o : others) {
      ASSERT_GE((o.x.cast<double>() - s.position).norm(), 0.002) << s.position.transpose();
    }
    // Inside the square but for the sampling: the edge is known to a fraction of the 0.9 mm spacing.
    const double inset = std::min({s.position.x(), s.position.y(), side - s.position.x(), side - s.position.y()});
    EXPECT_GE(inset, 0.002 - 3e-4) << s.position.transpose();
  }
  std::cout << "random 47 mm square amid other skin: " << layout->shots.size() << " shots\n";
}

TEST(ShotLayout, AScanVoxelSparserThanTheSpotStillGivesTheWholeLattice) {
  // A 2 mm voxel (the scan's) leaves about three samples under a 4 mm spot: the normal's kernel widens to
  // the six nearest samples instead of giving the site up.
  std::vector<SurfacePoint> sparse;
  std::uint64_t state = 12345;
  auto jitter = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5) * 0.0012;  // +-0.6 mm
  };
  for (double x = 0; x <= 0.047 + 1e-9; x += 0.002) {
    for (double y = 0; y <= 0.047 + 1e-9; y += 0.002) {
      const Eigen::Vector3d p(std::clamp(x + jitter(), 0.0, 0.047), std::clamp(y + jitter(), 0.0, 0.047), 0.0);
      sparse.push_back(point(p, Eigen::Vector3d::UnitZ()));
    }
  }
  auto layout = layoutShots(sparse, {}, {});
  ASSERT_TRUE(layout) << layout.error().message;
  EXPECT_GE(layout->shots.size(), 138u);
  EXPECT_EQ(layout->rejectedOffSkin, 0u);
  const Patch fine = flatPatch(0.047, 0.0001);
  auto c = evaluateCoverage(fine.points, disks(*layout), {0.004}, fine.areas);
  ASSERT_TRUE(c);
  EXPECT_GE(c->coveredFraction, 0.77);
  EXPECT_LT(c->overlapFraction, 1e-4);
}

namespace {

/// A flat half annulus 9 mm wide (radii 16 and 25 mm), like an upper lip: two spots and a bit across, its
/// edges curved. The rest of the 60 x 60 mm square bounds it.
struct Band {
  static constexpr double r0 = 0.016, r1 = 0.025;
  std::vector<SurfacePoint> band, around;
  std::vector<double> areas;
  Band() {
    const double step = 0.00025;
    for (double x = -0.03 + step / 2; x < 0.03; x += step) {
      for (double y = -0.005 + step / 2; y < 0.03; y += step) {
        const double r = std::hypot(x, y);
        const bool inBand = y >= 0 && r >= r0 && r <= r1;
        (inBand ? band : around).push_back(point({x, y, 0}, Eigen::Vector3d::UnitZ()));
        if (inBand) areas.push_back(step * step);
      }
    }
  }
  void expectInside(const RegionShotLayout& layout) const {
    for (const LayoutShot& s : layout.shots) {  // every disk inside the band
      const double r = std::hypot(s.position.x(), s.position.y());
      EXPECT_GE(r, r0 + 0.002 - 4e-4) << s.position.transpose();
      EXPECT_LE(r, r1 - 0.002 + 4e-4) << s.position.transpose();
      EXPECT_GE(s.position.y(), 0.002 - 4e-4) << s.position.transpose();
    }
  }
};

}  // namespace

TEST(ShotLayout, ANarrowCurvedBandGetsAChainAlongItsRim) {
  const Band b0;
  const auto& band = b0.band;
  const auto& around = b0.around;
  const auto& areas = b0.areas;
  ShotLayoutParams lattice;
  lattice.rimChain = false;
  lattice.relax = false;
  ShotLayoutParams rim;
  rim.relax = false;
  auto without = layoutShots(band, around, lattice);
  auto with = layoutShots(band, around, rim);
  ASSERT_TRUE(without && with);
  auto scored = [&](const RegionShotLayout& l) {
    auto c = evaluateCoverage(band, disks(l), {0.004}, areas);
    EXPECT_TRUE(c);
    return c ? *c : CoverageResult{};
  };
  const CoverageResult a = scored(*without), b = scored(*with);
  std::printf("band: lattice %zu shots Phi %.3f | with the rim chain %zu shots (%zu on the rim) Phi %.3f\n",
              without->shots.size(), a.coveredFraction, with->shots.size(), with->rimShots, b.coveredFraction);
  EXPECT_GT(with->rimShots, 20u);
  EXPECT_GT(with->shots.size(), without->shots.size() + 2);
  EXPECT_GT(b.coveredFraction, a.coveredFraction + 0.03);
  EXPECT_EQ(b.overlapFraction, 0.0);
  b0.expectInside(*with);
  // Each edge's chain is visited along it: every move to the next shot is a spot (the chain's step), but
  // one from the outer edge to the inner.
  std::size_t longer = 0;
  for (std::size_t k = 1; k < with->shots.size(); ++k) {
    if ((with->shots[k].position - with->shots[k - 1].position).norm() > 0.0045) ++longer;
  }
  EXPECT_LE(longer, 1u);
}

TEST(ShotLayout, AHoleNearlyASpotWideGetsAShotWhenTheShotsAroundGiveWay) {
  // The lattice alone on the band (no rim chain) leaves holes along the curved edges; with the shots
  // around them giving way a little, more disks fit, still inside the band and a spot apart.
  const Band b;
  ShotLayoutParams fixed;
  fixed.rimChain = false;
  fixed.relax = false;
  ShotLayoutParams relaxed = fixed;
  relaxed.relax = true;
  auto before = layoutShots(b.band, b.around, fixed);
  auto after = layoutShots(b.band, b.around, relaxed);
  ASSERT_TRUE(before && after);
  std::printf("band, lattice only: %zu shots | relaxed %zu (%zu added)\n", before->shots.size(), after->shots.size(),
              after->relaxedShots);
  EXPECT_EQ(before->relaxedShots, 0u);
  EXPECT_GE(after->relaxedShots, 2u);
  EXPECT_GE(after->shots.size(), before->shots.size() + 2);
  b.expectInside(*after);
  for (std::size_t i = 0; i < after->shots.size(); ++i) {
    for (std::size_t j = i + 1; j < after->shots.size(); ++j) {
      EXPECT_GE((after->shots[i].position - after->shots[j].position).norm(), 0.004) << i << " " << j;
    }
  }
  auto c = evaluateCoverage(b.band, disks(*after), {0.004}, b.areas);
  auto c0 = evaluateCoverage(b.band, disks(*before), {0.004}, b.areas);
  ASSERT_TRUE(c && c0);
  EXPECT_EQ(c->overlapFraction, 0.0);
  EXPECT_GT(c->coveredFraction, c0->coveredFraction + 0.03);
}
