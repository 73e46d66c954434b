// Straight tool moves checked in joint space (linear_move.hpp) and the treatment's motion through a plan
// (treatment_motion.hpp). The controller's movel is re-created here independently: a trapezoid along
// max(|dp|, r * angle), position lerp and orientation slerp, inverse kinematics followed from the start,
// joint speed and acceleration taken by finite differences at the controller's 2 ms cycle.
#include "pipeline/linear_move.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>

#include "pipeline/treatment_motion.hpp"

namespace skinlaser {
namespace {

constexpr double kDt = 0.002;

struct Peaks {
  double speed = 0, acceleration = 0;
};

/// The joints' peak speed and acceleration of the controller running this move.
Peaks simulateMoveL(const Pose& from, const Pose& to, const Joints& start, double v, double a) {
  const Eigen::Quaterniond r0(from.linear());
  Eigen::Quaterniond r1(to.linear());
  if (r0.dot(r1) < 0) r1.coeffs() = -r1.coeffs();
  const double length = std::max((to.translation() - from.translation()).norm(), 0.1 * r0.angularDistance(r1));
  // Trapezoid (or triangle) of distance `length`.
  const double vPeak = length >= v * v / a ? v : std::sqrt(length * a);
  const double tAccel = vPeak / a;
  const double duration = 2 * tAccel + (length - vPeak * vPeak / a) / vPeak;
  auto position = [&](double t) {
    if (t >= duration) return length;
    if (t < tAccel) return 0.5 * a * t * t;
    if (t <= duration - tAccel) return 0.5 * a * tAccel * tAccel + vPeak * (t - tAccel);
    const double r = duration - t;
    return length - 0.5 * a * r * r;
  };
  Joints q = start, qd{};
  Peaks peaks;
  for (double t = kDt; t < duration + kDt; t += kDt) {
    const double s = position(t) / length;
    const Pose pose =
        makePose(r0.slerp(s, r1).toRotationMatrix(), from.translation() + s * (to.translation() - from.translation()));
    const auto next = closestIkSolution(pose, q);
    EXPECT_TRUE(next.has_value());
    if (!next) return peaks;
    for (int i = 0; i < 6; ++i) {
      const double v1 = ((*next)[i] - q[i]) / kDt;
      peaks.speed = std::max(peaks.speed, std::abs(v1));
      peaks.acceleration = std::max(peaks.acceleration, std::abs(v1 - qd[i]) / kDt);
      qd[i] = v1;
    }
    q = *next;
  }
  return peaks;
}

const Joints kStart = {0.27746, -0.90184, 3.97222, -3.07038, -1.29333, 1.57080};

Pose rotatedAboutTool(const Pose& T, const Eigen::Vector3d& axis, double angle) {
  Pose out = T;
  out.linear() = T.linear() * Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return out;
}

TEST(LinearMove, ClearOfSingularitiesTheRequestedSpeedStands) {
  const Pose from = forwardKinematics(kStart);
  Pose to = from;
  to.translation() += Eigen::Vector3d(0.004, 0.001, -0.002);
  auto move = planLinearMove(from, to, kStart);
  ASSERT_TRUE(move) << move.error().message;
  EXPECT_DOUBLE_EQ(move->speed, 0.04);
  EXPECT_DOUBLE_EQ(move->acceleration, 0.5);
  EXPECT_NEAR(move->pathLength, std::sqrt(16e-6 + 1e-6 + 4e-6), 1e-12);
  const Pose end = forwardKinematics(move->end);
  EXPECT_LT((end.translation() - to.translation()).norm(), 1e-9);
  const Peaks peaks = simulateMoveL(from, to, kStart, move->speed, move->acceleration);
  EXPECT_LE(peaks.speed, move->peakJointSpeed * 1.05 + 1e-6);
  EXPECT_LT(peaks.acceleration, 15.0);
}

TEST(LinearMove, NearTheWristSingularityItSlowsDownUntilTheJointsKeepTheirLimits) {
  Joints q = kStart;
  q[4] = 0.12;  // |sin q5| = 0.12: close to the wrist singularity, still a usable pose
  const Pose from = forwardKinematics(q);
  // Tilt the tool by 4 degrees about its y axis while moving 3 mm: the wrist joints swing fast.
  Pose to = rotatedAboutTool(from, Eigen::Vector3d::UnitY(), 4.0 * M_PI / 180);
  to.translation() += from.linear() * Eigen::Vector3d(0.003, 0, 0);
  const Peaks asked = simulateMoveL(from, to, q, 0.04, 0.5);
  ASSERT_GT(asked.acceleration, 15.0) << "the requested move itself must overrun a joint for this test to mean much";
  auto move = planLinearMove(from, to, q);
  ASSERT_TRUE(move) << move.error().message;
  EXPECT_LT(move->speed * move->acceleration, 0.04 * 0.5);
  const Peaks safe = simulateMoveL(from, to, q, move->speed, move->acceleration);
  EXPECT_LE(safe.speed, 0.8 * M_PI * 1.05);
  EXPECT_LE(safe.acceleration, 0.8 * 15.0 * 1.1) << "speed " << move->speed << " accel " << move->acceleration;
}

TEST(LinearMove, ALineThroughTheWristSingularityIsRefusedSayingWhere) {
  Joints a = kStart, b = kStart;
  a[4] = 0.08;
  b[4] = -0.08;
  auto move = planLinearMove(forwardKinematics(a), forwardKinematics(b), a);
  ASSERT_FALSE(move);
  EXPECT_EQ(move.error().code, ErrorCode::Unreachable);
  EXPECT_NE(move.error().message.find("of the line"), std::string::npos) << move.error().message;
}

TEST(LinearMove, NonFiniteInputIsRefused) {
  const Pose from = forwardKinematics(kStart);
  Pose to = from;
  to.translation().x() = NAN;
  auto move = planLinearMove(from, to, kStart);
  ASSERT_FALSE(move);
  EXPECT_EQ(move.error().code, ErrorCode::InvalidArgument);
  LinearMoveParams p;
  p.speed = -1;
  EXPECT_FALSE(planLinearMove(from, from, kStart, p));
}

PlannedShot shotAt(const Joints& q) {
  PlannedShot s;
  s.pose.T_B_E = forwardKinematics(q);
  s.joints = q;
  s.position = s.pose.T_B_E.translation();
  s.normal = -s.pose.T_B_E.linear().col(2);  // the tool looks down its z axis onto the skin
  return s;
}

/// The shot's flange pose d out along its normal.
Pose outAlongNormal(const PlannedShot& s, double d) {
  return makePose(s.pose.T_B_E.linear(), s.pose.T_B_E.translation() + d * s.normal);
}

/// The first shot pose, elbow from `elbowFrom` down to `elbowTo` in `step`, wrist over a full turn, with the
/// wrist clear of its singularity and `wanted` true.
std::optional<PlannedShot> searchShot(double elbowFrom, double elbowTo, double step,
                                      const std::function<bool(const PlannedShot&)>& wanted) {
  for (double elbow = elbowFrom; elbow > elbowTo; elbow -= step) {
    for (double wrist = -3.1; wrist < 3.1; wrist += 0.1) {
      const PlannedShot s = shotAt({0.0, -0.6, elbow, wrist, -1.5708, 0.0});
      if (singularityMeasure(*s.joints).wrist > 0.3 && wanted(s)) return s;
    }
  }
  return std::nullopt;
}

TEST(TreatmentMotion, ApproachShotsRetractAndReturnInOrder) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "nose";
  Joints q = kStart;
  for (int i = 0; i < 4; ++i) {
    r.shots.push_back(shotAt(q));
    q[0] += 0.01;
  }
  r.shots[2].joints.reset();  // unreachable: left out
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->shots, 3u);
  EXPECT_EQ(motion->hops, 0u);
  ASSERT_EQ(motion->steps.size(), 6u);  // approach, 3 shots, retract, return
  EXPECT_EQ(motion->steps[0].kind, MotionStep::Kind::Joint);
  EXPECT_EQ(motion->steps[1].shot, std::optional<std::size_t>(0));
  EXPECT_EQ(motion->steps[2].shot, std::optional<std::size_t>(1));
  EXPECT_EQ(motion->steps[3].shot, std::optional<std::size_t>(3));
  EXPECT_EQ(motion->steps[4].what, "nose: retract");
  EXPECT_EQ(motion->steps[5].what, "return to the start pose");
  // The approach sits 50 mm out along the first shot's normal.
  const Pose above = forwardKinematics(motion->steps[0].q);
  EXPECT_NEAR((above.translation() - r.shots[0].position).dot(r.shots[0].normal), 0.05, 1e-6);
  for (const MotionStep& s : motion->steps) {
    if (s.kind != MotionStep::Kind::Linear) continue;
    EXPECT_LE(s.speed, 0.04);
    EXPECT_GT(s.speed, 0.0);
  }
}

TEST(TreatmentMotion, AHopReplacesALineThroughASingularity) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "forehead";
  Joints a = kStart, b = kStart;
  a[4] = 0.5;
  b[4] = -0.5;
  r.shots = {shotAt(a), shotAt(b)};
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->hops, 1u);
  EXPECT_EQ(motion->shots, 2u);
  // approach, shot 1, back out, joint move to shot 2's approach, shot 2, retract, return
  ASSERT_EQ(motion->steps.size(), 7u);
  EXPECT_EQ(motion->steps[3].kind, MotionStep::Kind::Joint);
  EXPECT_EQ(motion->steps[4].shot, std::optional<std::size_t>(1));
}

TEST(TreatmentMotion, NearTheEdgeOfTheReachTheApproachComesCloser) {
  // A shot near full stretch with the tool pointing back towards the base: 50 mm out along the normal is
  // out of the arm's reach, 10 mm is not. Found by a search over elbow and wrist angles.
  const std::optional<PlannedShot> edge = searchShot(0.7, 0.1, 0.05, [](const PlannedShot& s) {
    return !closestIkSolution(outAlongNormal(s, 0.05), *s.joints) &&
           closestIkSolution(outAlongNormal(s, 0.01), *s.joints);
  });
  ASSERT_TRUE(edge) << "no shot pose at the edge of the reach found";
  ShotPlan plan;
  RegionPlan r;
  r.name = "forehead";
  r.shots = {*edge};
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(motion) << motion.error().message;
  ASSERT_EQ(motion->steps.size(), 4u);  // approach, the shot, retract, return
  // The approach and the retract stop short of 50 mm: at half or a fifth of it.
  const double approach = (forwardKinematics(motion->steps[0].q).translation() - edge->position).dot(edge->normal);
  const double retract = (forwardKinematics(motion->steps[2].q).translation() - edge->position).dot(edge->normal);
  for (const double d : {approach, retract}) {
    EXPECT_TRUE(std::abs(d - 0.025) < 1e-6 || std::abs(d - 0.01) < 1e-6) << d;
  }
}

TEST(TreatmentMotion, WhereTheNormalLeadsOutOfReachTheToolBacksAwayTowardsTheShoulder) {
  // A shot at the edge of the reach with the tool pointing straight back along the arm: even 10 mm out
  // along the normal is beyond full stretch, so the approach and the retract must lean towards the shoulder.
  const std::optional<PlannedShot> edge = searchShot(
      0.4, 0.09, 0.02, [](const PlannedShot& s) { return !closestIkSolution(outAlongNormal(s, 0.01), *s.joints); });
  ASSERT_TRUE(edge) << "no shot pose found where the normal leads out of reach";
  ShotPlan plan;
  RegionPlan r;
  r.name = "forehead";
  r.shots = {*edge};
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(motion) << motion.error().message;
  ASSERT_EQ(motion->steps.size(), 4u);  // approach, the shot, retract, return
  for (const std::size_t step : {std::size_t{0}, std::size_t{2}}) {
    const Eigen::Vector3d away = forwardKinematics(motion->steps[step].q).translation() - edge->position;
    const double degrees = std::acos(std::clamp(away.normalized().dot(edge->normal), -1.0, 1.0)) * 180 / M_PI;
    EXPECT_TRUE(std::abs(degrees - 30) < 0.01 || std::abs(degrees - 60) < 0.01) << degrees;
    EXPECT_GT(away.dot(edge->normal), 0.004) << "the tool left the skin";
    const Eigen::Vector3d shoulder(0, 0, DhParams::ur5().d[0]);
    const Eigen::Vector3d across = away - away.dot(edge->normal) * edge->normal;
    EXPECT_GT(across.dot(shoulder - edge->pose.T_B_E.translation()), 0.0) << "it leant away from the shoulder";
  }
}

TEST(TreatmentMotion, BesideTheWristSingularityTheToolTurnsAboutTheFocusAsItBacksOut) {
  // A shot just clear of the wrist singularity where every straight way out (along the normal or leaning
  // towards the shoulder, 50, 25 or 10 mm) brings the wrist's axis nearer the beam than the driver takes a
  // target (as happens beside a row's shot whose line to the next passes the singularity: a hop).
  const Joints a = {0.3, -1.8, 1.0, -2.0, -0.09, 0.5};
  const PlannedShot shot = shotAt(a);
  const Eigen::Vector3d n = shot.normal, shoulder(0, 0, DhParams::ur5().d[0]);
  Eigen::Vector3d in = shoulder - shot.pose.T_B_E.translation();
  in = (in - in.dot(n) * n).normalized();
  for (const double degrees : {0.0, 30.0, 60.0}) {
    const Eigen::Vector3d out = std::cos(degrees * M_PI / 180) * n + std::sin(degrees * M_PI / 180) * in;
    for (const double d : {0.05, 0.025, 0.01}) {
      Pose T = shot.pose.T_B_E;
      T.translation() += d * out;
      ASSERT_FALSE(planCheckedLine(shot.pose.T_B_E, T, a, 0.04, TreatmentMotionParams{}))
          << degrees << " degrees, " << d << " m: the straight way out is clear";
    }
  }
  ShotPlan plan;
  RegionPlan r;
  r.name = "right_cheek";
  // Reached along the row from a shot on the same arm branch, farther from the singularity.
  Joints before = a;
  before[4] = -0.2;
  r.shots = {shotAt(before), shot};
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(motion) << motion.error().message;
  ASSERT_EQ(motion->steps.size(), 5u);  // approach, the two shots, retract, return
  const MotionStep& retract = motion->steps[3];
  EXPECT_EQ(retract.what, "right_cheek: retract");
  EXPECT_NEAR(motion->steps[2].q[4], a[4], 1e-6);  // at the shot on the plan's branch
  // The retract's target: the focal point (here the flange's origin) straight out along the normal, the
  // tool turned 5 or 10 degrees about it, the wrist clear of its singularity.
  {
    const MotionStep& m = retract;
    const Pose T = forwardKinematics(m.q);
    const Eigen::Vector3d moved = T.translation() - shot.pose.T_B_E.translation();
    EXPECT_GE(moved.dot(n), 0.01 - 1e-9);
    EXPECT_LT((moved - moved.dot(n) * n).norm(), 1e-9);
    const double turn = Eigen::AngleAxisd(shot.pose.T_B_E.linear().transpose() * T.linear()).angle() * 180 / M_PI;
    EXPECT_TRUE(std::abs(turn - 5) < 1e-6 || std::abs(turn - 10) < 1e-6) << turn;
    EXPECT_GE(singularityMeasure(m.q).wrist, SingularityMargins{}.wrist);
  }
}

TEST(TreatmentMotion, AbsurdMotionParametersAreRefusedSayingWhich) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "nose";
  r.shots = {shotAt(kStart)};
  plan.regions.push_back(r);
  ASSERT_TRUE(planTreatmentMotion(plan, kStart));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::function<void(TreatmentMotionParams&)>, std::string>> cases = {
      {[](TreatmentMotionParams& p) { p.toolSpeed = 0; }, "tool speed"},
      {[&](TreatmentMotionParams& p) { p.toolAcceleration = nan; }, "tool speed and acceleration"},
      {[](TreatmentMotionParams& p) { p.jointSpeed = -1; }, "joint speed"},
      {[](TreatmentMotionParams& p) { p.approachDistance = -0.01; }, "approach distance"},
      {[](TreatmentMotionParams& p) { p.focalTolerance = 0; }, "focal tolerance"},
      {[](TreatmentMotionParams& p) { p.line.sampleSpacing = 0; }, "sample spacing"},
      {[](TreatmentMotionParams& p) { p.line.margin = 1.5; }, "margin"},
      {[&](TreatmentMotionParams& p) { p.T_E_L.translation().z() = nan; }, "T_E_L"},
  };
  for (const auto& [spoil, what] : cases) {
    TreatmentMotionParams params;
    spoil(params);
    auto motion = planTreatmentMotion(plan, kStart, params);
    ASSERT_FALSE(motion) << what;
    EXPECT_EQ(motion.error().code, ErrorCode::InvalidArgument) << what;
    EXPECT_NE(motion.error().message.find(what), std::string::npos) << motion.error().message;
  }
}

TEST(TreatmentMotion, APlanWithoutReachableShotsIsRefused) {
  ShotPlan plan;
  RegionPlan r;
  r.name = "nose";
  r.shots = {shotAt(kStart)};
  r.shots[0].joints.reset();
  plan.regions.push_back(r);
  auto motion = planTreatmentMotion(plan, kStart);
  ASSERT_FALSE(motion);
  EXPECT_NE(motion.error().message.find("no reachable shot"), std::string::npos);
}

}  // namespace
}  // namespace skinlaser

namespace skinlaser {
namespace {

/// A region "nose" with a shot at each flange pose, its focus `pL` out, each reached from the one before
/// (the first from `q`).
Expected<RegionPlan> noseShotsAt(std::initializer_list<Pose> flanges, const Eigen::Vector3d& pL, Joints q) {
  RegionPlan r;
  r.name = "nose";
  for (const Pose& E : flanges) {
    PlannedShot s;
    s.pose.T_B_E = E;
    auto j = checkReachable(E, q);
    if (!j) return tl::unexpected(j.error());
    s.joints = q = *j;
    s.position = E * pL;
    s.normal = -E.linear().col(2);
    r.shots.push_back(s);
  }
  return r;
}

TEST(TreatmentMotion, TheLasersFocusKeepsToTheChordWhereTheToolTurns) {
  // Two shots 4 mm apart on skin that turns by 30 degrees (the side of the nose): with the focus 175 mm
  // out of the flange one straight flange move would swing it 6 mm off the chord between the shots.
  TreatmentMotionParams params;
  params.T_E_L = makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.175});
  const Eigen::Vector3d pL = params.T_E_L.translation();
  Joints q = kStart;
  const Pose E0 = forwardKinematics(q);
  Pose E1 = rotatedAboutTool(E0, Eigen::Vector3d::UnitX(), 30.0 * M_PI / 180);
  // Place the second flange pose so that its focus is 4 mm from the first's.
  const Eigen::Vector3d f0 = E0 * pL, f1 = f0 + E0.linear() * Eigen::Vector3d(0, 0.004, 0);
  E1.translation() = f1 - E1.linear() * pL;
  ShotPlan plan;
  auto nose = noseShotsAt({E0, E1}, pL, q);
  ASSERT_TRUE(nose) << nose.error().message;
  plan.regions.push_back(*nose);
  auto motion = planTreatmentMotion(plan, kStart, params);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->split, 1u);
  EXPECT_EQ(motion->hops, 0u);
  // Walk the pieces from shot 1 to shot 2: every flange line keeps the focus within 0.5 mm of the chord.
  std::size_t first = 0, last = 0;
  for (std::size_t i = 0; i < motion->steps.size(); ++i) {
    if (motion->steps[i].shot == std::optional<std::size_t>(0)) first = i;
    if (motion->steps[i].shot == std::optional<std::size_t>(1)) last = i;
  }
  ASSERT_GE(last, first + 2) << "the move should come in pieces";
  double worst = 0;
  for (std::size_t i = first + 1; i <= last; ++i) {
    const Pose a = motion->steps[i - 1].T_B_E, b = motion->steps[i].T_B_E;
    const Eigen::Quaterniond ra(a.linear()), rb(b.linear());
    for (int k = 0; k <= 50; ++k) {
      const double t = k / 50.0;
      const Eigen::Vector3d flange = a.translation() + t * (b.translation() - a.translation());
      const Eigen::Vector3d focus = flange + ra.slerp(t, rb).toRotationMatrix() * pL;
      const Eigen::Vector3d along = (f1 - f0).normalized();
      const Eigen::Vector3d offChord = (focus - f0) - (focus - f0).dot(along) * along;
      worst = std::max(worst, offChord.norm());
    }
  }
  EXPECT_LE(worst, 0.5e-3 + 1e-6);
  // Without the split (identity T_E_L: the focus is the flange) it is one move.
  auto plain = planTreatmentMotion(plan, kStart);
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->split, 0u);
}

TEST(TreatmentMotion, ATurnAboutTheBeamLeavesTheFocusOnTheChordInOneMove) {
  // Two shots 4 mm apart, the second turned 40 degrees about the beam (a roll that moves a TOF sensor off
  // the nose's ridge): the focus stays on the beam's axis, so no piece is needed.
  TreatmentMotionParams params;
  params.T_E_L = makePose(Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.175});
  const Eigen::Vector3d pL = params.T_E_L.translation();
  const Pose E0 = forwardKinematics(kStart);
  Pose E1 = rotatedAboutTool(E0, Eigen::Vector3d::UnitZ(), 40.0 * M_PI / 180);
  E1.translation() = E0.translation() + E0.linear() * Eigen::Vector3d(0.004, 0, 0);
  ShotPlan plan;
  auto nose = noseShotsAt({E0, E1}, pL, kStart);
  ASSERT_TRUE(nose) << nose.error().message;
  plan.regions.push_back(*nose);
  auto motion = planTreatmentMotion(plan, kStart, params);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_EQ(motion->split, 0u);
  EXPECT_EQ(motion->hops, 0u);
  std::size_t last = 0;
  for (std::size_t i = 0; i < motion->steps.size(); ++i) {
    if (motion->steps[i].shot == std::optional<std::size_t>(1)) last = i;
  }
  ASSERT_GT(last, 0u);
  EXPECT_EQ(motion->steps[last - 1].shot, std::optional<std::size_t>(0));  // one move from shot 1 to shot 2
  const Pose a = motion->steps[last - 1].T_B_E, b = motion->steps[last].T_B_E;
  const Eigen::Quaterniond ra(a.linear()), rb(b.linear());
  const Eigen::Vector3d f0 = E0 * pL, f1 = E1 * pL;
  double worst = 0;
  for (int k = 0; k <= 50; ++k) {
    const double t = k / 50.0;
    const Eigen::Vector3d focus =
        a.translation() + t * (b.translation() - a.translation()) + ra.slerp(t, rb).toRotationMatrix() * pL;
    worst = std::max(worst, (focus - (f0 + t * (f1 - f0))).norm());
  }
  EXPECT_LE(worst, 1e-9);
}

TEST(TreatmentMotion, AMoveWhoseTargetTheDriverWouldRefuseIsRefusedBeforeAnythingMoves) {
  // The driver refuses a movel target nearer a singularity than its margins (UrRobot::moveL); the plan's
  // straight moves are held to the same margins at their targets, though a line may pass nearer. Here the
  // target margin asks for a wrist the shot has on none of its arm branches (|sin q5| = 0.30 on this one,
  // 0.99 on the one the approach takes): with the default margins the same plan passes.
  ShotPlan plan;
  RegionPlan r;
  r.name = "forehead";
  Joints q = kStart;
  q[4] = -0.3;
  r.shots = {shotAt(q)};
  plan.regions.push_back(r);
  ASSERT_TRUE(planTreatmentMotion(plan, kStart));
  TreatmentMotionParams params;
  params.targetMargins.wrist = 0.995;
  auto motion = planTreatmentMotion(plan, kStart, params);
  ASSERT_FALSE(motion);
  // Every approach tried failed; the message gives the first one's reason.
  EXPECT_NE(motion.error().message.find("forehead: approach of shot 1"), std::string::npos) << motion.error().message;
}

}  // namespace
}  // namespace skinlaser
